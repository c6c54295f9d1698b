// The camera inside hollow objects only: fog reaches every ray, and the glass ball's
// Fresnel reflection inside it follows the ratio of its index to the one it leaves to.
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 6 }
#declare Mist = rgb <0.7, 0.75, 0.8>;
camera { location <0, 1.5, -5> look_at <0, 0.8, 0> angle 55 }
light_source { <4, 8, -5> color rgb 1.2 }
background { color rgb <0.2, 0.3, 0.5> }
fog { distance 7 color Mist }
plane { z, 9 hollow pigment { checker rgb <0.3, 0.8, 0.4>, rgb <0.9, 0.9, 0.6> } }
sphere { <-1.2, 1, 0>, 1 pigment { rgbf <0.9, 0.95, 1, 0.9> }
         finish { reflection { 0.1, 1 fresnel } } interior { ior 1.5 } }
plane { y, 0 pigment { color rgb <0.8, 0.7, 0.5> } }
