// Total internal reflection in a turned glass block (dense glass), with a coloured reflection.
#version 3.7;
global_settings { assumed_gamma 1.0 }
global_settings { max_trace_level 12 }
#declare Lamp = rgb <1.2, 1.1, 1.0>;
#declare Glass = rgb <0.8, 0.95, 0.9>;
#declare Mirror = rgb <0.3, 0.25, 0.2>;
camera { location <0, 2.5, -6> look_at <0, 0.8, 0> angle 45 }
light_source { <4, 8, -5> color Lamp }
light_source { <-6, 5, -2> color rgb 0.5 }
background { color rgb <0.2, 0.3, 0.5> }
box { <-1.2, 0.01, -1.2>, <1.2, 1.5, 1.2> rotate y*30 pigment { Glass filter 0.9 } finish { phong 0.9 phong_size 80 reflection Mirror } interior { ior 1.9 } }
plane { y, 0 pigment { color rgb <0.8, 0.7, 0.5> } finish { reflection 0.2 } }
box { <-5, 0, 3>, <5, 4, 3.2> pigment { color rgb <0.9, 0.3, 0.2> } }
