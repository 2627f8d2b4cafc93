// Dike on a foundation layer (the erosion scenes): plane section, upstream side
// (reservoir) on the left. Ground surface y = 0, foundation y in [-Hf, 0],
// x = 0 at the left end of the foundation. With the default parameters:
//
//              (38,6) +----+ (42,6)  crest
//   reservoir       .  fill  .
//   1V:3H        .      (1)     .   1V:3H
//  (0,0) ------+------------------+------- (80,0)  ground
//   |        (20,0)           (60,0)       |
//   |          foundation (2)              |
//  (0,-5) -------------------------------- (80,-5)
//
// Points: upstream toe x_ut = ext, upstream crest edge x_uc = x_ut + su*Hd,
// downstream crest edge x_dc = x_uc + crest, downstream toe x_dt = x_dc + sd*Hd,
// right end x_end = x_dt + ext.
//
// Mesh: all quadrilaterals. The fill under the crest (between the verticals from the
// crest edges) is structured; the two fill wedges and the foundation are meshed by
// MeshAdapt (Mesh.Algorithm 1), recombined (Blossom) and subdivided
// (SubdivisionAlgorithm 1). The fill/foundation interface is a line of nodes
// shared by both (conforming). Quads are about h in the fill and grow to about
// h_far at the two ends of the foundation.
//
// With ht > 0 a rock toe (a drain of coarse rockfill) takes the fill's downstream tip: the
// triangle between the downstream face, the ground and the vertical x_r = x_dt - sd*ht, where
// the face is ht high. The fill then meets the ground at a right angle instead of in a
// zero-thickness wedge.
//
// Ids (MSH 2.2 -> deal.II GridIn::read_msh):
//   Physical Surface(1): dike fill                                  -> material id 1
//   Physical Surface(2): foundation                                 -> material id 2
//   Physical Surface(3): rock toe (only with ht > 0)                -> material id 3
//   Physical Curve(1):   base y = -Hf (fixed)                       -> boundary id 1
//   Physical Curve(2):   vertical ends x = 0, x = x_end (rollers)   -> boundary id 2
//   Physical Curve(3):   in contact with the reservoir: upstream ground
//                        (x in [0, x_ut], y = 0) and upstream face  -> boundary id 3
//   Physical Curve(4):   rest of the free surface: crest, downstream
//                        face (and the rock toe's), downstream ground
//                        (x in [x_dt, x_end])                     -> boundary id 4
//
// Parameters (override with gmsh -setnumber NAME VALUE):
If(!Exists(h)) h = 1; EndIf             // quad size in the fill [m]
If(!Exists(h_far)) h_far = 2*h; EndIf   // quad size at the ends of the foundation [m]
If(!Exists(Hf)) Hf = 5; EndIf           // foundation thickness [m]
If(!Exists(ext)) ext = 20; EndIf        // foundation extent beyond each toe [m]
If(!Exists(Hd)) Hd = 6; EndIf           // dike height [m]
If(!Exists(crest)) crest = 4; EndIf     // crest width [m]
If(!Exists(su)) su = 3; EndIf           // upstream slope, horizontal per vertical
If(!Exists(sd)) sd = 3; EndIf           // downstream slope, horizontal per vertical
If(!Exists(ht)) ht = 0; EndIf           // rock toe height [m] (0: none)

x_ut = ext;
x_uc = x_ut + su*Hd;
x_dc = x_uc + crest;
x_dt = x_dc + sd*Hd;
x_end = x_dt + ext;

lc = 2*h;          // characteristic lengths before the subdivision halves them
lc_far = 2*h_far;

Point(1) = {0, -Hf, 0, lc_far};
Point(2) = {x_end, -Hf, 0, lc_far};
Point(3) = {x_end, 0, 0, lc_far};
Point(4) = {x_dt, 0, 0, lc};
Point(5) = {x_dc, 0, 0, lc};
Point(6) = {x_uc, 0, 0, lc};
Point(7) = {x_ut, 0, 0, lc};
Point(8) = {0, 0, 0, lc_far};
Point(9) = {x_dc, Hd, 0, lc};
Point(10) = {x_uc, Hd, 0, lc};

Line(1) = {1, 2};    // base
Line(2) = {2, 3};    // right end
Line(3) = {3, 4};    // downstream ground
Line(5) = {5, 6};    // interface under the crest block
Line(6) = {6, 7};    // interface under the upstream wedge
Line(7) = {7, 8};    // upstream ground
Line(8) = {8, 1};    // left end
Line(9) = {7, 10};   // upstream face
Line(10) = {10, 9};  // crest
Line(12) = {6, 10};  // internal vertical from the upstream crest edge
Line(13) = {5, 9};   // internal vertical from the downstream crest edge
Curve Loop(1) = {12, -9, -6};       // upstream wedge (loops counter-clockwise)
Plane Surface(1) = {1};
Curve Loop(2) = {13, -10, -12, -5}; // crest block
Plane Surface(2) = {2};
If(ht > 0)
  x_r = x_dt - sd*ht;
  Point(11) = {x_r, 0, 0, lc};
  Point(12) = {x_r, ht, 0, lc};
  Line(4) = {11, 5};   // interface under the downstream wedge
  Line(11) = {9, 12};  // downstream face above the rock toe
  Line(14) = {4, 11};  // rock toe on the foundation
  Line(15) = {12, 4};  // rock toe's face
  Line(16) = {11, 12}; // rock toe / fill
  Curve Loop(3) = {-11, -13, -4, 16};
  Plane Surface(3) = {3};
  Curve Loop(5) = {-15, -16, -14};
  Plane Surface(5) = {5};
  Curve Loop(4) = {1, 2, 3, 14, 4, 5, 6, 7, 8};
  Plane Surface(4) = {4};
  Physical Surface(3) = {5};
  Physical Curve(4) = {10, 11, 15, 3};
Else
  Line(4) = {4, 5};    // interface under the downstream wedge
  Line(11) = {9, 4};   // downstream face
  Curve Loop(3) = {-11, -13, -4};     // downstream wedge
  Plane Surface(3) = {3};
  Curve Loop(4) = {1, 2, 3, 4, 5, 6, 7, 8};  // foundation
  Plane Surface(4) = {4};
  Physical Curve(4) = {10, 11, 3};
EndIf
nc = Ceil(crest/lc);
nh = Ceil(Hd/lc);
Transfinite Curve{5, 10} = nc + 1;
Transfinite Curve{12, 13} = nh + 1;
Transfinite Surface{2} = {5, 6, 10, 9};

Physical Surface(1) = {1, 2, 3};
Physical Surface(2) = {4};
Physical Curve(1) = {1};
Physical Curve(2) = {2, 8};
Physical Curve(3) = {7, 9};

Mesh.Algorithm = 1;
Mesh.RecombineAll = 1;
Mesh.SubdivisionAlgorithm = 1;
Mesh.Smoothing = 5;
