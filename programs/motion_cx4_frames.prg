' Frames on an Epson CX4-A601S: a work Local taught by three points, a Tool for a 120 mm gripper, a fixed
' deburring spindle as ECP 2, relative moves in the Tool, Jump3 over an obstacle and CP blending.

Function main
    Motor On
    Power High
    Speed 30
    Accel 40, 40
    SpeedS 150, 100, 80
    AccelS 1500, 1500

    TLSet 1, XY(0, 0, 120, 0, 0, 0)         ' the gripper: 120 mm out of the flange
    Tool 1
    ' the work table, taught at its origin, along its X edge and towards its Y edge
    Local 1, XY(250, -100, 200, 0, 0, 0), XY(350, -100, 200, 0, 0, 0), XY(250, 0, 200, 0, 0, 0)

    Go XY(20, 20, 50, 0, 0, 180) /1 /R /A /NF
    Move XY(20, 20, 0, 0, 0, 180) /1        ' down onto the table
    TMove XY(0, 0, -30, 0, 0, 0)            ' back off 30 mm along the gripper axis
    Move XY(80, 20, 30, 0, 0, 180) /1 CP    ' a CP pair: no stop at the corner
    Move XY(80, 80, 30, 0, 0, 180) /1
    Where 1

    ' over an obstacle to the spindle: depart up, span, approach down
    Jump3 Here +Z(80), XY(200, 230, 330, 0, 0, 180), XY(200, 230, 300, 0, 0, 180)

    ' deburr the part's edge on the fixed spindle (ECP 2): the part slides past the spindle at SpeedS
    ECPSet 2, XY(200, 280, 300, 0, 0, 0)
    ECP 2
    Move XY(220, 230, 300, 20, 0, 180) ECP
    Arc3 XY(230, 240, 305, 40, 0, 180), XY(220, 250, 300, 60, 0, 180) ECP
    ECP 0
    Go XY(250, 0, 400, 0, 0, 180) /R
    Print "done"
Fend
