// fade_distance and fade_power: light fades inside the glass, for rays and shadows (power 2
// and the exponential fade of power >= 1000; a fade_distance without a power halves it).
#version 3.7;
global_settings { assumed_gamma 1.0 }
#declare Lamp = rgb <1.3, 1.2, 1.1>;
#declare Amber = rgb <1, 0.7, 0.3>;
camera { location <0, 2.5, -6> look_at <0, 0.8, 0> angle 50 }
light_source { <2, 9, -3> color Lamp }
background { color rgb <0.2, 0.3, 0.5> }
box { <-1, 0.01, -1>, <1, 1.5, 1> rotate y*30 translate x*-1.6 pigment { Amber filter 0.9 } finish { phong 0.9 } interior { ior 1.6 fade_distance 1.5 fade_power 2 } }
sphere { <0.6, 0.7, 0>, 0.7 pigment { rgbf <0.3, 0.6, 0.9, 1> } interior { fade_distance 0.8 fade_power 1001 } }
sphere { <2.1, 0.6, -0.4>, 0.6 pigment { rgbf <0.9, 0.9, 0.9, 1> } interior { ior 1.2 fade_distance 0.5 } }
plane { y, 0 pigment { color rgb <0.8, 0.7, 0.5> } }
box { <-5, 0, 3>, <5, 4, 3.2> pigment { color rgb <0.9, 0.3, 0.2> } }
