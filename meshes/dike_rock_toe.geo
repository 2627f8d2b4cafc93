// The dike of dike.geo with a rock toe (fe_app/scenes/rock_toe.prm): a 1V:2.25H downstream
// slope whose lowest 4/3 m are rockfill, so that no fill ends in a zero-thickness wedge at the
// toe. With the default parameters the downstream toe is at (55.5, 0), the rock toe spans
// x = 52.5..55.5 and the right end of the foundation is x = 75.5.
//
//              (38,6) +----+ (42,6)  crest
//   reservoir       .  fill  .
//   1V:3H        .      (1)     .  1V:2.25H
//                             (52.5,1.33) +  rock toe (3)
//  (0,0) ------+-------------------------+--+------- (75.5,0)  ground
//            (20,0)                 (52.5,0) (55.5,0)
//              foundation (2)
//
// Every parameter of dike.geo can still be set (gmsh -setnumber NAME VALUE).
If(!Exists(sd)) sd = 2.25; EndIf
If(!Exists(ht)) ht = 4/3; EndIf
Include "dike.geo";
