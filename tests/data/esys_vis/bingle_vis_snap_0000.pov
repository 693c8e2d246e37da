background {rgb <1,1,1>}

camera {
orthographic
location <0.0,0.0,20.0>
direction <0.0,0.0,0.1>
up <0.0,20.499999999999996,0.0>
right <-27.33333333333333,0.0,0.0>
look_at <0.0,0.0,0.0>
}light_source {
<0.0,0.0,20.0>
rgb <1,1,1>
shadowless
}

sphere {<0,0,0> 1.0
pigment {rgb <1,0,0>}
translate <-4.999,4.999,-4.999>}

sphere {<0,0,0> 1.5
pigment {rgb <1,0,0>}
translate <4.999,4.999,4.999>}

