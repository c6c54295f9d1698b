// fade_color with fade_power >= 1000: exp(-(1 - F) d / fade_distance) per channel, F a
// constant (a literal colour, white, black), in rays and shadows, a glass inside another.
#version 3.7;
global_settings { assumed_gamma 1.0 }
#declare Lamp = rgb <1.3, 1.2, 1.1>;
#declare Floor = rgb <0.8, 0.7, 0.5>;
camera { location <0, 2.5, -6> look_at <0, 0.8, 0> angle 55 }
light_source { <2, 9, -3> color Lamp }
background { color rgb <0.2, 0.3, 0.5> }
box { <-1, 0.01, -1>, <1, 1.5, 1> rotate y*30 translate x*-1.7 pigment { rgbf <1, 1, 1, 0.95> } finish { phong 0.9 } interior { ior 1.5 fade_distance 0.8 fade_power 1001 fade_color rgb <0.9, 0.5, 0.2> } }
sphere { <0.5, 0.75, 0>, 0.75 pigment { rgbf <0.9, 0.95, 1, 1> } interior { ior 1.3 fade_distance 0.6 fade_power 1000 fade_color rgb <0.1, 0.6, 0.8> } }
sphere { <0.5, 0.75, 0>, 0.3 pigment { rgbf 1 } interior { ior 1.1 fade_distance 0.3 fade_power 2 fade_color rgb <0.8, 0.2, 0.6> } }
sphere { <2.1, 0.6, -0.4>, 0.6 pigment { rgbf <0.9, 0.9, 0.9, 1> } interior { fade_distance 0.4 fade_power 2000 fade_color rgb 1 } }
sphere { <-0.4, 0.35, -1.6>, 0.35 pigment { rgbt <1, 1, 1, 0.9> } interior { fade_distance 0.2 fade_power 1000 fade_color rgb 0 } }
plane { y, 0 pigment { checker color Floor color rgb <0.3, 0.35, 0.4> } }
box { <-5, 0, 3>, <5, 4, 3.2> pigment { color rgb <0.9, 0.3, 0.2> } }
