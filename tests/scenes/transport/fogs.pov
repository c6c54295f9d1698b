// Three fogs with filters (more fogs than objects), each filtering what lies behind it.
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 1.5, -5> look_at <0, 0.8, 0> angle 50 }
light_source { <4, 8, -5> color rgb 1.2 }
background { color rgb <0.2, 0.3, 0.5> }
fog { distance 8 color rgb <0.7, 0.75, 0.8> filter 0.5 }
fog { distance 20 color rgb <0.7, 0.3, 0.2> filter 0.7 }
fog { distance 30 color rgbf <0.2, 0.3, 0.9, 0.4> }
sphere { <0, 1, 0>, 1 pigment { rgb <0.9, 0.2, 0.2> } }
sphere { <1.8, 0.7, 1>, 0.7 pigment { rgbt <0.5, 0.9, 0.5, 0.5> } }
