background {rgb <0.5,0.5,0.5>}

camera {
orthographic
location <10.0,5.0,20.0>
direction <0.0,0.0,0.1>
up <0.0,8.2,0.0>
right <-10.933333333333332,0.0,0.0>
look_at <0.0,0.5,0.0>
}light_source {
<10.0,5.0,20.0>
rgb <1,1,1>
shadowless
}

sphere {<0,0,0> 0.75
pigment {rgb <1,0,0>}finish { ambient 0.2 diffuse 0.5 reflection 0.25 specular 0.4 roughness 0.01}
translate <1.25,-0.5,2.0>}

sphere {<0,0,0> 1.2
pigment {rgb <0.196078,0.6,0.8> image_map { transmit 0.3}}finish { ambient 0.3 diffuse 0.5 reflection 0.25 specular 0.4 roughness 0.01}
translate <-3.0,0.3333333333333333,0.1>}

