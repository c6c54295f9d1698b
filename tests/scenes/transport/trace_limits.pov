// max_trace_level and adc_bailout on transmitted rays: rows of glass panes, more than the
// trace level lets through on the left (refraction adds a level), more than the bailout on
// the right (panes without refraction add no level; each surface lowers the ray's weight).
#version 3.7;
global_settings { assumed_gamma 1.0 }
global_settings { max_trace_level 3 adc_bailout 0.3 }
#declare Lamp = rgb <1.2, 1.1, 1.0>;
#declare Pane = rgb <0.9, 0.8, 0.7>;
camera { location <0, 1.2, -6> look_at <0, 1, 0> angle 40 }
light_source { <3, 8, -6> color Lamp }
background { color rgb <0.3, 0.6, 0.9> }
box { <-2, 0.01, -1>, <-0.1, 2, -0.9> pigment { Pane filter 0.9 } interior { ior 1.3 } }
box { <-2, 0.01, -0.5>, <-0.1, 2, -0.4> pigment { Pane filter 0.9 } interior { ior 1.3 } }
box { <-2, 0.01, 0>, <-0.1, 2, 0.1> pigment { Pane filter 0.9 } interior { ior 1.3 } }
box { <0.1, 0.01, -1>, <2, 2, -0.9> pigment { Pane filter 0.9 } }
box { <0.1, 0.01, -0.5>, <2, 2, -0.4> pigment { Pane filter 0.9 } }
box { <0.1, 0.01, 0>, <2, 2, 0.1> pigment { Pane filter 0.9 } }
box { <0.1, 0.01, 0.5>, <2, 2, 0.6> pigment { Pane filter 0.9 } }
plane { y, 0 pigment { color rgb <0.8, 0.7, 0.5> } }
