// reflection { MIN, MAX falloff }, reflection { 1 fresnel } with an ior, metallic reflection
// of a declared colour (a term per part of the reflection), and Fresnel glass.
#version 3.7;
global_settings { assumed_gamma 1.0 }
#declare Chrome = rgb <0.8, 0.7, 0.5>;
#declare Gold = rgb <0.9, 0.6, 0.2>;
camera { location <0, 2, -6> look_at <0, 1, 0> angle 50 }
light_source { <4, 8, -5> color rgb 1.2 }
background { color rgb <0.2, 0.3, 0.5> }
sphere { <-1.6, 1, 0>, 1 pigment { rgb <0.1, 0.1, 0.1> } finish { reflection { 0.05, 0.9 falloff 2 } } }
sphere { <0.6, 1, 0>, 1 pigment { rgb 0.05 } finish { reflection { 1 fresnel } } interior { ior 1.5 } }
sphere { <0.3, 0.45, -1.6>, 0.45 pigment { rgbf <0.9, 1, 0.95, 0.95> } finish { reflection { 0.05, 1 fresnel } } interior { ior 1.5 } }
sphere { <2.4, 0.8, -0.5>, 0.8 pigment { Gold } finish { reflection { 0.2, Chrome metallic } } }
box { <-4, 0.01, 2>, <4, 3, 2.2> pigment { rgb <0.9, 0.3, 0.2> } }
plane { y, 0 pigment { color rgb <0.8, 0.7, 0.5> } finish { reflection { 0.3 metallic 0.5 } } }
