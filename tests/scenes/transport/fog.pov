// Constant fog of a declared colour with filter and transmit; no fog inside a glass ball
// that is not hollow, fog inside one that is.
#version 3.7;
global_settings { assumed_gamma 1.0 }
#declare Mist = rgb <0.7, 0.75, 0.8>;
#declare Lamp = rgb <1.2, 1.15, 1.1>;
camera { location <0, 1.5, -5> look_at <0, 0.8, 0> angle 55 }
light_source { <4, 8, -5> color Lamp }
background { color rgb <0.2, 0.3, 0.5> }
fog { distance 7 color Mist filter 0.4 transmit 0.1 }
sphere { <-1.2, 1, 0>, 1 pigment { rgb <0.9, 0.2, 0.2> } finish { reflection 0.3 } }
sphere { <1.4, 1.2, 2>, 1.2 pigment { rgbf <0.5, 0.9, 0.5, 0.9> } interior { ior 1.3 } }
sphere { <3.5, 1.2, 5>, 1.2 hollow pigment { rgbf <0.9, 0.9, 0.5, 0.9> } }
box { <-6, 0.01, 9>, <6, 5, 9.2> pigment { color rgb <0.3, 0.8, 0.4> } }
plane { y, 0 pigment { color rgb <0.8, 0.7, 0.5> } }
