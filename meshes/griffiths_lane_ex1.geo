// Griffiths & Lane (1999), Geotechnique 49(3), example 1: a 2:1 (2H:1V) slope,
// height H = 10 m, no foundation layer (the base is at toe level), crest platform
// 1.2H = 12 m on the left, face 2H = 20 m wide, base 32 m long.
//
//   (0,10) +-----------+ (12,10)  crest
//          |           | .
//          |   rect    |   .   face 1V:2H
//          | (struct.) | tri  .
//   (0,0)  +-----------+--------+ (32,0)  toe
//                    (12,0)
//
// Mesh: all quadrilaterals. The block under the crest is structured (transfinite);
// the triangle under the face is meshed by MeshAdapt (Mesh.Algorithm 1),
// recombined (Blossom) and subdivided (SubdivisionAlgorithm 1), so its quads have
// edges about h long. The internal line x = 12 splits the 153 degree crest corner
// into 90 + 63 degrees; the 26.6 degree toe angle is the geometry's.
//
// Ids (MSH 2.2 -> deal.II GridIn::read_msh):
//   Physical Surface(1): soil                          -> material id 1
//   Physical Curve(1):   base y = 0 (fixed)            -> boundary id 1
//   Physical Curve(2):   left side x = 0 (rollers)     -> boundary id 2
//   Physical Curve(4):   free surface (crest and face) -> boundary id 4
//
// Parameters (override with gmsh -setnumber NAME VALUE):
If(!Exists(h)) h = 0.75; EndIf        // target quad edge length [m]
If(!Exists(H)) H = 10; EndIf          // slope height [m]
If(!Exists(crest)) crest = 1.2*H; EndIf   // crest platform width [m]
If(!Exists(face)) face = 2*H; EndIf       // horizontal extent of the face [m]

lc = 2*h;  // characteristic length before the subdivision into quads halves it
nx = Ceil(crest/h);
ny = Ceil(H/h);

Point(1) = {0, 0, 0, lc};
Point(2) = {crest, 0, 0, lc};
Point(3) = {crest + face, 0, 0, lc};
Point(4) = {crest, H, 0, lc};
Point(5) = {0, H, 0, lc};

Line(1) = {1, 2};   // base under the crest
Line(2) = {2, 3};   // base under the face
Line(3) = {3, 4};   // face
Line(4) = {4, 5};   // crest
Line(5) = {5, 1};   // left side
Line(6) = {2, 4};   // internal line x = crest

Curve Loop(1) = {1, 6, 4, 5};
Plane Surface(1) = {1};
Curve Loop(2) = {2, 3, -6};
Plane Surface(2) = {2};

// counts before subdivision (each segment is halved afterwards)
Transfinite Curve{1, 4} = Ceil(nx/2) + 1;
Transfinite Curve{5, 6} = Ceil(ny/2) + 1;
Transfinite Surface{1} = {1, 2, 4, 5};

Physical Surface(1) = {1, 2};
Physical Curve(1) = {1, 2};
Physical Curve(2) = {5};
Physical Curve(4) = {3, 4};

// MeshAdapt (1) gave the best quads near the toe for h from 0.25 to 1 (Frontal-Delaunay,
// 6, left a few cells with a scaled Jacobian of 0.25 there at some h; 8 segfaults in 4.8.4)
Mesh.Algorithm = 1;
Mesh.RecombineAll = 1;
Mesh.SubdivisionAlgorithm = 1;
Mesh.Smoothing = 5;
