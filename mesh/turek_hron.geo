// The structure of the Turek & Hron 2006 FSI benchmark (in m): the cylinder
// of radius 0.05 centred at (0.2, 0.2) and the elastic beam 0.35 x 0.02
// attached to it, whose lower right corner is (0.6, 0.19). Physical surface
// 2 is the cylinder (with the part of the beam's rectangle inside it),
// physical surface 1 the beam; element size h (ifed: Structure/Mesh/Mesh size).
SetFactory("OpenCASCADE");
If (!Exists(h))
  h = 0.005;
EndIf
Disk(1) = {0.2, 0.2, 0, 0.05};
Rectangle(2) = {0.2, 0.19, 0, 0.4, 0.02};
BooleanFragments{ Surface{1}; Delete; }{ Surface{2}; Delete; }
cylinder() = Surface In BoundingBox{0.149, 0.149, -1, 0.251, 0.251, 1};
beam() = Surface In BoundingBox{0.24, 0.189, -1, 0.601, 0.211, 1};
Physical Surface(2) = {cylinder()};
Physical Surface(1) = {beam()};
MeshSize{ PointsOf{ Surface{:}; } } = h;
Mesh.MeshSizeMax = h;
