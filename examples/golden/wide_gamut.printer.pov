// A wide-gamut scene: colours are linear Rec. 2020.  The cyan and the deep
// green lie outside sRGB but offset print can reach much of them, so the printer
// result keeps printer colours that a monitor lacks.
#version 3.7;
global_settings { assumed_gamma 1.0 }

// ddr: working-space rec2020

#declare Lamp  = rgb <0.98897, 0.98896, 0.95931>;
#declare Cyan  = rgb <0.050461, 0.45375, 0.60493>;
#declare Leaf  = rgb <0.12696, 0.50295, 0.11984>;
#declare Lemon = rgb <0.81079, 0.7586, 0.055728>;
#declare Stone = rgb <0.45396, 0.45397, 0.45394>;

camera { location <0, 2, -6>  look_at <0, 0.6, 0>  angle 44 }
light_source { <-4, 9, -7> color Lamp }
light_source { <6, 5, -3> color Lamp * 0.25  shadowless }
background { color rgb <0.2, 0.2, 0.2> }

box      { <-2.8, 0, -0.6>, <-1.4, 1.4, 0.8>  pigment { color Cyan }  rotate <0, 20, 0> }
cylinder { <0, 0, 0.5>, <0, 1.6, 0.5>, 0.6  pigment { color Leaf } }
sphere   { <2, 0.7, -0.3>, 0.7  pigment { color Lemon }  finish { diffuse 0.7 } }
plane    { y, 0  pigment { color Stone } }
