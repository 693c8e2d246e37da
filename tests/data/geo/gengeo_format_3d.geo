LSMGeometry 1.2
BoundingBox -2 -2 -2 8 8 10.5
PeriodicBoundaries 0 0 0
Dimension 3D
BeginParticles
Simple
4
1e-05 -0.5 0.3333333333 0.5 10 -1
1 1 1 0.25 11 0
2 1 1 0.1428571429 12 1
5.123456789 6 7 0.5 13 2
EndParticles
BeginConnect
2
10 13 -1
11 12 3
EndConnect
