LSMGeometry 1.2
BoundingBox -2 -2 0.0 8 8 0.0 
PeriodicBoundaries 0 0 0
Dimension 2D
BeginParticles
Simple
4
1e-05 -0.5 0 0.5 10 0
1 1 0 0.25 11 1
2 1 0 0.1428571429 12 2
5.123456789 6 0 0.5 13 3
EndParticles
BeginConnect
1
11 12 3
EndConnect
