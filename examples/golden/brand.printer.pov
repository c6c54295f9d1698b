// A locked brand colour: the logo red must print exactly as specified, so
// ddrc may only change the lighting and the other surfaces around it.
#version 3.7;
global_settings { assumed_gamma 1.0 }

// ddr: lock Brand
// ddr: weight Skin 10

#declare Brand = rgb <0.75, 0.06, 0.08>;
#declare Skin  = rgb <0.77239, 0.6109, 0.50342>;
#declare Lamp  = rgb <1.0151, 0.97524, 0.89343>;
#declare Wall  = rgb <0.09995, 0.4501, 0.80026>;
#declare Table = rgb <0.65267, 0.47392, 0.29695>;

camera { location <0, 2, -6>  look_at <0, 0.9, 0>  angle 45 }
light_source { <5, 10, -5> color Lamp }
light_source { <-6, 4, -3> color Lamp * 0.3  shadowless }
background { color Wall }

box { <-2.6, 0, 0.5>, <-0.8, 1.8, 1.2>      // the logo block
  pigment { color Brand }
  finish { ambient 0.1 diffuse 0.7 }
}
sphere { <1.2, 0.9, 0>, 0.9
  pigment { color Skin }
  finish { diffuse 0.7 phong 0.4 phong_size 30 }
}
plane { y, 0  pigment { color Table }  finish { reflection 0.1 } }
