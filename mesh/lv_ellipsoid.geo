// Idealized left ventricle of Land et al. (2015), "Verification of cardiac
// mechanics software: benchmark problems and solutions for testing active and
// passive material behaviour", Proc. R. Soc. A 471: 20150641 (Problems 2, 3).
//
// Truncated prolate-ellipsoid shell, units mm, apex along -z, base plane z = 5:
//   endocardium  x^2/7^2  + y^2/7^2  + z^2/17^2 = 1
//   epicardium   x^2/10^2 + y^2/10^2 + z^2/20^2 = 1
//   wall         = region between the two surfaces with z <= 5
//
// Usage (linear tetrahedra):
//   gmsh -3 -format msh22 -setnumber h 2 lv_ellipsoid.geo -o lv_h2.msh
//
// Physical tags (deal.II GridIn::read_msh: volume tag -> material_id,
// surface tag -> boundary_id):
//   Physical Volume  0 : myocardial wall
//   Physical Surface 1 : endocardium
//   Physical Surface 2 : epicardium
//   Physical Surface 3 : base (flat ring at z = 5)

SetFactory("OpenCASCADE");
// OCC's default bounding boxes of BSpline surfaces come from the untrimmed
// control net and are far too loose (e.g. endocardium reported as z in
// [-17,17], x in [-14,7]); compute them from the STL tessellation instead.
Geometry.OCCBoundsUseStl = 1;

DefineConstant[ h = {2.0, Name "mesh size"} ];

r_s_endo = 7.0;  r_l_endo = 17.0;
r_s_epi  = 10.0; r_l_epi  = 20.0;
z_base   = 5.0;
eps      = 0.5;  // bounding-box tolerance (features are >= 3 mm apart)

// Unit spheres dilated to the two ellipsoids.
Sphere(1) = {0, 0, 0, 1};
Dilate {{0, 0, 0}, {r_s_epi, r_s_epi, r_l_epi}} { Volume{1}; }
Sphere(2) = {0, 0, 0, 1};
Dilate {{0, 0, 0}, {r_s_endo, r_s_endo, r_l_endo}} { Volume{2}; }

// Box covering everything above the base plane.
Box(3) = {-2*r_s_epi, -2*r_s_epi, z_base, 4*r_s_epi, 4*r_s_epi, 2*r_l_epi};

// wall = epi-ellipsoid minus endo-ellipsoid minus the box
wall() = BooleanDifference{ Volume{1}; Delete; }{ Volume{2, 3}; Delete; };

If (#wall() != 1)
  Error("Expected exactly one wall volume, got %g", #wall());
  Exit;
EndIf

// Identify the boundary surfaces by bounding boxes (independent of OCC numbering).
// base: the only surface lying in the plane z = z_base
base() = Surface In BoundingBox{-r_s_epi-eps, -r_s_epi-eps, z_base-eps,
                                 r_s_epi+eps,  r_s_epi+eps, z_base+eps};
// endocardium: surface(s) contained in |x|,|y| <= r_s_endo, z in [-r_l_endo, z_base]
endo() = Surface In BoundingBox{-r_s_endo-eps, -r_s_endo-eps, -r_l_endo-eps,
                                 r_s_endo+eps,  r_s_endo+eps, z_base+eps};
endo() -= base();
// epicardium: every other boundary surface of the wall
all() = Abs(Boundary{ Volume{wall()}; });
epi() = all();
epi() -= base();
epi() -= endo();

If (#base() != 1 || #endo() != 1 || #epi() != 1 || #all() != 3)
  Error("Unexpected boundary: %g base, %g endo, %g epi, %g total surfaces",
        #base(), #endo(), #epi(), #all());
  Exit;
EndIf

Physical Volume(0)  = {wall()};
Physical Surface(1) = {endo()};
Physical Surface(2) = {epi()};
Physical Surface(3) = {base()};

// Uniform element size h.
Mesh.MeshSizeMin = h;
Mesh.MeshSizeMax = h;
Mesh.MeshSizeFromCurvature = 0;
Mesh.MeshSizeExtendFromBoundary = 1;
Mesh.ElementOrder = 1;
