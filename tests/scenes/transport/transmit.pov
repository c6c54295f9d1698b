// transmit and rgbft: light through a surface whatever its colour, and both at once.
#version 3.7;
global_settings { assumed_gamma 1.0 }
#declare Lamp = rgb <1.1, 1.0, 1.2>;
#declare Veil = rgbt <0.9, 0.4, 0.2, 0.6>;
#declare Mist = rgbft <0.3, 0.5, 0.9, 0.4, 0.3>;
camera { location <0, 2, -6> look_at <0, 0.8, 0> angle 45 }
light_source { <-3, 9, -6> color Lamp }
light_source { <5, 4, -3> color rgb 0.4 shadowless }
sphere { <-1.2, 0.9, 0>, 0.9 pigment { Veil } finish { ambient 0.2 diffuse 0.7 } }
sphere { <1.1, 0.8, -0.3>, 0.8 pigment { Mist } finish { phong 0.8 phong_size 60 } }
cylinder { <0, 0.01, 1.2>, <0, 2.5, 1.2>, 0.35 pigment { color 0.3 } }
plane { y, 0 pigment { color rgb <0.7, 0.75, 0.6> } }
box { <-4, 0, 2.5>, <4, 4, 2.7> pigment { color rgb <0.3, 0.4, 0.8> } }
