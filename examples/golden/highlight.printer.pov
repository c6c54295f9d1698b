// An over-bright highlight: a glossy ball under a strong key light.  The phong
// highlight and the lit side of the ball are brighter than a monitor's white;
// clipping them per pixel flattens the ball and bleaches its reflection.
#version 3.7;
global_settings { assumed_gamma 1.0 }

#declare Key   = rgb <0.59305, 0.56799, 0.52716>;
#declare Fill  = rgb <0.31903, 0.31882, 0.31907>;
#declare Ball  = rgb <1, 0.71672, 0.27968>;
#declare Floor = rgb <1, 0.9961, 1>;
#declare Sky   = rgb <0.252, 0.35275, 0.55464>;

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
