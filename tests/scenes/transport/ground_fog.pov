// Ground fog (fog_type 2, fog_offset, fog_alt, a turned up vector) over a constant fog.
#version 3.7;
global_settings { assumed_gamma 1.0 }
#declare Mist = rgb <0.8, 0.8, 0.85>;
#declare Haze = rgb <0.3, 0.2, 0.1>;
camera { location <0, 2, -6> look_at <0, 1, 0> angle 60 }
light_source { <4, 8, -5> color rgb 1.2 }
background { color rgb <0.2, 0.3, 0.5> }
fog { fog_type 2 distance 3 color Mist fog_offset 0.5 fog_alt 0.4 rotate z*10 }
fog { distance 40 color Haze }
sphere { <-1.5, 1, 1>, 1 pigment { rgb <0.9, 0.2, 0.2> } }
sphere { <1.5, 0.8, 3>, 0.8 pigment { rgbt <0.5, 0.7, 0.9, 0.7> } }
cylinder { <3, 0.01, 8>, <3, 4, 8>, 0.5 pigment { rgb <0.9, 0.9, 0.2> } }
plane { y, 0 pigment { color rgb <0.8, 0.7, 0.5> } }
