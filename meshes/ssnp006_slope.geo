// code_aster SSNP006 slope: x in [0, 18] m, y in [0, 6.5] m; ground at y = 2 for
// x <= 3, face 1V:2H from the toe (3, 2) to the crest edge (12, 6.5), crest y = 6.5.
//
//   (0,2)  +--------+ (3,2) toe     . (12,6.5)+--------+ (18,6.5)
//          |   S1   |  .  face    .   S2      |   S3   |
//          |        |      .   .              |        |
//   (0,0)  +--------+-----------------------+----------+ (18,0)
//                 (3,0)                    (12,0)
//
// Mesh: structured (transfinite) quadrilaterals in three blocks split by the
// verticals x = 3 and x = 12 (so the toe and the crest edge are grid nodes with
// a line going down from them). All blocks share nv rows. Block S1 (height 2 m)
// has square cells of 2/nv; S2, under the face, grows its column widths
// geometrically from 2/nv at the toe to 6.5/nv under the crest edge, so its cells
// stay close to square; S3 has columns of about 6.5/nv.
// With nv = Ceil(4.25/h): the mean cell height over the section is about h.
//
// Ids (MSH 2.2 -> deal.II GridIn::read_msh):
//   Physical Surface(1): soil                                  -> material id 1
//   Physical Curve(1):   base y = 0 (fixed)                    -> boundary id 1
//   Physical Curve(2):   sides x = 0 and x = 18 (ux = 0)       -> boundary id 2
//   Physical Curve(4):   free surface (ground, face, crest)    -> boundary id 4
//
// Parameters (override with gmsh -setnumber NAME VALUE):
If(!Exists(h)) h = 0.5; EndIf            // nominal quad size [m]
If(!Exists(L)) L = 18; EndIf             // domain width [m]
If(!Exists(x_toe)) x_toe = 3; EndIf      // toe abscissa [m]
If(!Exists(x_crest)) x_crest = 12; EndIf // crest edge abscissa [m]
If(!Exists(y_toe)) y_toe = 2; EndIf      // ground level left of the toe [m]
If(!Exists(y_crest)) y_crest = 6.5; EndIf // crest level [m]

nv = Ceil(0.5*(y_toe + y_crest)/h);  // rows
a = y_toe/nv;                        // cell size at the toe
b = y_crest/nv;                      // cell size under the crest edge
n1 = Ceil(x_toe/a);                  // columns of S1
w = x_crest - x_toe;
r = (w - a)/(w - b);                 // geometric ratio from a to b over w
n2 = Round(Log(b/a)/Log(r)) + 1;     // columns of S2
r2 = (b/a)^(1/(n2 - 1));
n3 = Ceil((L - x_crest)/b);          // columns of S3

Point(1) = {0, 0, 0};
Point(2) = {x_toe, 0, 0};
Point(3) = {x_crest, 0, 0};
Point(4) = {L, 0, 0};
Point(5) = {L, y_crest, 0};
Point(6) = {x_crest, y_crest, 0};
Point(7) = {x_toe, y_toe, 0};
Point(8) = {0, y_toe, 0};

Line(1) = {1, 2};    // base
Line(2) = {2, 3};    // base
Line(3) = {3, 4};    // base
Line(4) = {4, 5};    // right side
Line(5) = {5, 6};    // crest
Line(6) = {7, 6};    // face, from the toe up
Line(7) = {7, 8};    // ground left of the toe
Line(8) = {8, 1};    // left side
Line(9) = {2, 7};    // internal vertical under the toe
Line(10) = {3, 6};   // internal vertical under the crest edge

Curve Loop(1) = {1, 9, 7, 8};
Plane Surface(1) = {1};
Curve Loop(2) = {2, 10, -6, -9};
Plane Surface(2) = {2};
Curve Loop(3) = {3, 4, 5, -10};
Plane Surface(3) = {3};

Transfinite Curve{8, 9, 10, 4} = nv + 1;
Transfinite Curve{1, 7} = n1 + 1;
Transfinite Curve{2, 6} = n2 + 1 Using Progression r2;
Transfinite Curve{3, 5} = n3 + 1;
Transfinite Surface{1} = {1, 2, 7, 8};
Transfinite Surface{2} = {2, 3, 6, 7};
Transfinite Surface{3} = {3, 4, 5, 6};
Recombine Surface{1, 2, 3};

Physical Surface(1) = {1, 2, 3};
Physical Curve(1) = {1, 2, 3};
Physical Curve(2) = {8, 4};
Physical Curve(4) = {7, 6, 5};
