// Interiors inside interiors: an air bubble in a glass ball, overlapping glass balls, and a
// union whose children share its interior.
#version 3.7;
global_settings { assumed_gamma 1.0 }
#declare Lamp = rgb <1.2, 1.1, 1.0>;
#declare Glass = rgb <0.9, 0.95, 1.0>;
camera { location <0, 1.8, -5.5> look_at <0, 0.9, 0> angle 50 }
light_source { <3, 8, -6> color Lamp }
background { color rgb <0.3, 0.35, 0.5> }
sphere { <-1.3, 1, 0>, 0.95 pigment { Glass filter 0.9 } interior { ior 1.5 } }
sphere { <-1.3, 1, 0>, 0.45 pigment { rgbf <1, 1, 1, 0.95> } interior { ior 1.0 } }
sphere { <0.6, 0.8, 0>, 0.7 pigment { Glass filter 0.8 } interior { ior 1.4 } }
sphere { <1.3, 0.8, 0>, 0.6 pigment { rgbf <1, 0.8, 0.8, 0.85> } interior { ior 1.2 } }
union { box { <-0.4, 0.01, -1.6>, <-0.02, 0.6, -1.2> } box { <0.02, 0.01, -1.6>, <0.4, 0.6, -1.2> }
        pigment { rgbf <0.8, 1, 0.8, 0.9> } interior { ior 1.45 } }
box { <-3, 0.01, 1.5>, <-1, 2, 1.7> pigment { color rgb <0.9, 0.2, 0.1> } }
box { <-1, 0.01, 1.5>, <3, 2, 1.7> pigment { color rgb <0.1, 0.8, 0.2> } }
plane { y, 0 pigment { color rgb <0.8, 0.7, 0.5> } }
