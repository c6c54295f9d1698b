// interior { ior }: a glass ball and a water ball refract the checkered-by-boxes room behind.
#version 3.7;
global_settings { assumed_gamma 1.0 }
#declare Lamp = rgb <1.2, 1.1, 1.0>;
#declare Glass = rgb <0.85, 0.95, 0.9>;
camera { location <0, 1.6, -5> look_at <0, 0.9, 0> angle 50 }
light_source { <3, 7, -6> color Lamp }
background { color rgb <0.25, 0.35, 0.6> }
sphere { <-0.9, 1, 0>, 0.9 pigment { Glass filter 0.9 } finish { phong 0.9 phong_size 120 reflection 0.08 } interior { ior 1.5 } }
sphere { <1.2, 0.7, -0.5>, 0.7 pigment { rgbf <0.7, 0.85, 1, 0.95> } interior { ior 1.33 } }
box { <-3, 0, 1.5>, <-1, 2, 1.7> pigment { color rgb <0.9, 0.2, 0.1> } }
box { <-1, 0, 1.5>, <1, 2, 1.7> pigment { color rgb <0.1, 0.8, 0.2> } }
box { <1, 0, 1.5>, <3, 2, 1.7> pigment { color rgb <0.9, 0.9, 0.2> } }
plane { y, 0 pigment { color rgb <0.8, 0.7, 0.5> } }
