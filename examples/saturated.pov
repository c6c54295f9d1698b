// Saturated sRGB colours sent to a printer: three glossy primaries on a grey floor.
// Offset print cannot reach these reds, greens and blues, so the ball colours and
// the lamp must move for the picture to print as rendered.
#version 3.7;
global_settings { assumed_gamma 1.0 }

#declare Lamp  = rgb <1.3, 1.25, 1.2>;
#declare Red   = rgb <0.95, 0.02, 0.02>;
#declare Green = rgb <0.03, 0.9, 0.05>;
#declare Blue  = rgb <0.02, 0.03, 0.92>;
#declare Floor = rgb 0.5;

camera { location <0, 2.4, -7.5>  look_at <0, 0.7, 0>  angle 45 }
light_source { <3, 9, -7> color Lamp }
background { color rgb 0.05 }

#declare Gloss = finish { ambient 0.1 diffuse 0.65 phong 0.5 phong_size 40 }

sphere { <-2.1, 0.9, 0>, 0.9  pigment { color Red }   finish { Gloss } }
sphere { < 0.0, 0.9, 0>, 0.9  pigment { color Green } finish { Gloss } }
sphere { < 2.1, 0.9, 0>, 0.9  pigment { color Blue }  finish { Gloss } }
plane  { y, 0  pigment { color Floor } }
