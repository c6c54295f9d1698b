// An over-bright highlight: a glossy ball under a strong key light.  The phong
// highlight and the lit side of the ball are brighter than a monitor's white;
// clipping them per pixel flattens the ball and bleaches its reflection.
#version 3.7;
global_settings { assumed_gamma 1.0 }

#declare Key   = rgb <0.58656, 0.56005, 0.52163>;
#declare Fill  = rgb <0.32465, 0.32443, 0.32469>;
#declare Ball  = rgb <1, 0.7023, 0.27844>;
#declare Floor = rgb <1, 0.99592, 1>;
#declare Sky   = rgb <0.25178, 0.35243, 0.55415>;

camera { location <0, 1.6, -5>  look_at <0, 0.9, 0>  angle 45 }
light_source { <4, 8, -6> color Key }
light_source { <-6, 3, -4> color Fill  shadowless }
background { color Sky }

sphere { <0, 1, 0>, 1
  pigment { color Ball }
  finish { ambient 0.1 diffuse 0.7 phong 0.8 phong_size 50 }
}
plane { y, 0
  pigment { color Floor }
  finish { diffuse 0.6 reflection 0.15 }
}
