// Saturated sRGB colours sent to a printer: three glossy primaries on a grey floor.
// Offset print cannot reach these reds, greens and blues, so the ball colours and
// the lamp must move for the picture to print as rendered.
#version 3.7;
global_settings { assumed_gamma 1.0 }

#declare Lamp  = rgb <0.85069, 0.81858, 0.78593>;
#declare Red   = rgb <0.934, 0.076828, 0.038758>;
#declare Green = rgb <0.06366, 1, 0.05186>;
#declare Blue  = rgb <0.051694, 0.045479, 1>;
#declare Floor = rgb <0.68444, 0.6822, 0.68017>;

camera { location <0, 2.4, -7.5>  look_at <0, 0.7, 0>  angle 45 }
light_source { <3, 9, -7> color Lamp }
background { color rgb 0.05 }

#declare Gloss = finish { ambient 0.1 diffuse 0.65 phong 0.5 phong_size 40 }

sphere { <-2.1, 0.9, 0>, 0.9  pigment { color Red }   finish { Gloss } }
sphere { < 0.0, 0.9, 0>, 0.9  pigment { color Green } finish { Gloss } }
sphere { < 2.1, 0.9, 0>, 0.9  pigment { color Blue }  finish { Gloss } }
plane  { y, 0  pigment { color Floor } }
