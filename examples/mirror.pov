// Semantic integrity: a magenta ball in front of a mirror, and the same ball
// again in the mirror.  Its reflection is a polynomial in the same colour, so
// when DDR changes Ball the reflection changes with it; per-pixel clipping
// would treat the two separately.
#version 3.7;
global_settings { assumed_gamma 1.0  max_trace_level 6 }

#declare Lamp   = rgb <1.2, 1.2, 1.15>;
#declare Ball   = rgb <0.85, 0.05, 0.75>;
#declare Glass  = rgb <0.8, 0.85, 0.9>;
#declare Ground = rgb <0.45, 0.45, 0.4>;

camera { location <2.2, 1.6, -4.5>  look_at <-0.4, 1, 1>  angle 55 }
light_source { <2, 7, -5> color Lamp }
background { color rgb <0.1, 0.1, 0.12> }

sphere { <-0.6, 0.8, 0.4>, 0.8
  pigment { color Ball }
  finish { ambient 0.1 diffuse 0.7 phong 0.6 phong_size 60 }
}
box { <-9, 0, 2>, <7, 5, 2.1>          // the mirror
  pigment { color rgb 0.05 }
  finish { ambient 0 diffuse 0.1 reflection Glass }
}
plane { y, 0  pigment { color Ground }  finish { diffuse 0.6 } }
