// Lights with media_attenuation: the fogs dim their shadow rays over each stretch
// between the transparent surfaces they cross, not inside a solid (not hollow) ball.
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 2.5, -7> look_at <0, 0.6, 0> angle 55 }
#declare Lamp = rgb <1.6, 1.5, 1.3>;
#declare Mist = rgb <0.6, 0.7, 0.8>;
#declare Haze = rgb <0.8, 0.5, 0.3>;
#declare Tint = rgbf <0.4, 0.9, 0.6, 0.7>;
light_source { <6, 9, -4> color Lamp media_attenuation on }
light_source { <-7, 5, -6> color rgb 0.5 }
light_source { <-2, 12, 6> color rgb 0.7 media_interaction on media_attenuation on }
background { color rgb <0.1, 0.2, 0.4> }
fog { distance 9 color Mist filter 0.4 }
fog { fog_type 2 distance 4 fog_offset 0.3 fog_alt 0.8 color Haze }
plane { y, 0 pigment { checker rgb 0.9, rgb <0.3, 0.4, 0.5> } hollow }
sphere { <-1.3, 1, 0>, 1 pigment { Tint } interior { ior 1.3 } }
sphere { <1.3, 1, 0.5>, 1 pigment { rgbt <1, 1, 1, 0.8> } hollow no }
sphere { <0.2, 0.5, -1.5>, 0.5 pigment { rgbt <0.9, 0.6, 0.4, 0.6> } hollow }
