// The scene every camera of tests/test_cameras.py looks at: things on all sides.
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 2, -6> look_at <0, 1, 0> }
light_source { <4, 8, -5> color rgb 1.2 }
background { color rgb <0.2, 0.3, 0.5> }
sphere { <-1.5, 1, 0>, 1 pigment { rgb <0.9, 0.2, 0.2> } finish { phong 0.5 } }
box { <0.5, 0.01, -0.5>, <2, 1.5, 1> rotate y*20 pigment { rgb <0.2, 0.8, 0.3> } }
cylinder { <0, 0.01, 3>, <0, 3, 3>, 0.5 pigment { rgb <0.9, 0.9, 0.2> } }
plane { y, 0 pigment { color rgb <0.8, 0.7, 0.5> } }
sphere { <0, 1, -8>, 1 pigment { rgb <0.3, 0.3, 0.9> } }
sphere { <-7, 2, -6>, 1.5 pigment { rgb <0.9, 0.5, 0.1> } }
