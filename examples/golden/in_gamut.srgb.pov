// A quiet scene that every device can show: muted colours under soft light.
// ddrc leaves it exactly as it is.
#version 3.7;
global_settings { assumed_gamma 1.0 }

#declare Lamp  = rgb <0.75, 0.74, 0.72>;
#declare Clay  = rgb <0.55, 0.42, 0.35>;
#declare Sage  = rgb <0.38, 0.45, 0.36>;
#declare Floor = rgb 0.5;
#declare Sky   = rgb <0.45, 0.47, 0.5>;

camera { location <0, 1.8, -5.5>  look_at <0, 0.7, 0>  angle 45 }
light_source { <3, 8, -6> color Lamp }
background { color Sky }

sphere { <-1, 0.8, 0>, 0.8  pigment { color Clay } finish { ambient 0.2 diffuse 0.6 } }
box    { <0.4, 0, -0.6>, <1.8, 1.2, 0.8>  pigment { color Sage } finish { ambient 0.2 diffuse 0.6 } rotate <0, -25, 0> }
plane  { y, 0  pigment { color Floor } finish { ambient 0.2 diffuse 0.6 } }
