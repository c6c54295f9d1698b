"""POV-Ray 3.7 reserved words that ddrc does not support (POV-Ray's list of
reserved words: ``source/parser/reservedwords.cpp``).  They cannot be names in POV-Ray, so the
lexer reports them as unsupported features rather than as unknown names."""
from __future__ import annotations

#: keyword -> hint appended to "POV-Ray feature 'K' is not supported by ddrc".
HINTS: dict[str, str] = {}

UNSUPPORTED: frozenset[str] = frozenset("""
aa_level aa_threshold abs absorption accuracy acos acosh   agate agate_turb
all all_intersections alpha altitude always_sample annular aoi append
arc_angle area_illumination array_size asc ascii asin asinh
atan atan2 atanh autostop  b_spline  
black_hole blob blur_samples bounded_by  bozo   brightness
bump_size bumps camera_view cartesian caustics cells ceil charset  chr
  clipped_by clock clock_delta clock_on collect   component
composite concat cone confidence  conserve_energy contained_by control0 control1
coords cos cosh count crackle crand cube cubic   cutaway_textures
 degrees density density_file density_map dents df3 difference
dispersion dispersion_samples dist_exp distance div
double_illuminate eccentricity error_bound evaluate exp expand exponent
exterior extinction  facets   falloff_angle  file_exists
 fisheye  flip floor focal_point fog fog_alt fog_offset
fog_type form fresnel  function gather gif global_lights  granite
gray gray_threshold grey height_field  hf_gray_16 hierarchy hollow hypercomplex
iff inside inside_vector int interior internal
interpolate intersection intervals inverse ior irid_wavelength isosurface jitter
jpeg julia lambda lathe  light_group   ln
load_file log   low_error_factor magnet major_radius mandel
map_type marble max max_extent max_gradient max_intersections
max_iteration max_sample max_trace maximum_reuse measure media    
merge   metric min min_extent minimum_reuse mm_per_unit mod 
nearest_count  no_bump_scale no_image no_radiosity no_reflection
no_shadow noise_generator number_of_waves
octaves  offset omega omnimax  once    orientation orthographic
panoramic   pass_through pattern pavement pgm
 photons pi   png   poly  polygon
pot pow ppm precision precompute pretrace_end pretrace_start  prod 
pwr  quadric quartic quaternion quick_color quick_colour quilted 
radians radiosity    range ratio reciprocal recursion_limit
refraction render repeat    ripples
samples save_file  scattering select sin
 sinh size smooth  solid sor spacing
    spline split_union spotted sqr sqrt square
srgb srgbf srgbft srgbt statistics str strcmp strength strlen strlwr strupr sturm
substr sum superellipsoid sys t tan tanh target  texture_list
tga thickness threshold   tiling tolerance toroidal torus trace
  triangular   turb_depth turbulence
ultra_wide_angle uv_indices uv_mapping uv_vectors val variance vaxis_rotate
vcross vdot   vlength vnormalize vrotate vstr warning
water_level waves width wood wrinkles write    
local subsurface translucency mm_per_unit
agate bokeh disc  rainbow sphere_sweep lemon ovus polynomial use_index use_color use_colour
use_alpha premultiplied
image_pattern no_image aperture  xyz gamma  tau now
if ifdef ifndef else elseif end while for switch case break range default undef
macro include declare fopen fclose read write debug error warning tiff exr hdr

""".split())

#: `#word` directives of POV-Ray other than #declare and #version.
DIRECTIVE_HINTS: dict[str, str] = {
    "#include": "declare the colours in the scene file",
    "#local": "use #declare",
}


#: POV-Ray's functions and constants that the expression language reads
#: (ddrlang.functions; the functions of arrays, in ddrlang.evaluate_expressions),
#: by the terminal the lexer gives them.
FUNCTIONS = frozenset("""
abs acos acosh asin asinh atan atan2 atanh ceil chr concat cos cosh degrees div exp floor
int ln log max min mod pow radians select sin sinh sqrt str strlen strlwr strupr substr
tan tanh val vaxis_rotate vcross vdot vlength vnormalize vrotate asc seed rand
strcmp bitwise_and bitwise_or bitwise_xor
dimensions dimension_size vstr min_extent max_extent trace inside vturbulence
""".split())
CONSTANTS = frozenset("""
pi clock clock_delta clock_on frame_number initial_clock final_clock initial_frame final_frame
""".split())
WORD_CLASSES = {word: "FUNCTION" for word in FUNCTIONS} | {word: "CONSTANT" for word in CONSTANTS}
