' The example of "Robotic manipulation of objects by an external reference point", on an Epson CX4.
'
' The robot holds a part (Tool 1, 100 mm out from the flange) and runs its edge along a tool fixed in the cell
' (ECP 1 at X 200, Y 200, Z 200): a straight edge (Move ... ECP), then a half-circle back (Arc ... ECP).
' The points (paper_ecp.pts) were taught with the part's edge touching the fixed tool: the part contacts are
' (-40, 0, 0) at P1, (40, 0, 0) at P2 and (0, 40, 0) at P3, in the part frame.

Function main
    Motor On
    Power High
    Speed 20
    Accel 20, 20
    SpeedS 50
    AccelS 500, 500

    TLSet 1, XY(0, 0, 100, 0, 0, 0)     ' the held part
    Tool 1
    ECPSet 1, XY(200, 200, 200, 0, 0, 0) ' the fixed tool, in robot coordinates
    ECP 1

    Go P1
    Print "contact at P1"
    Move P2 ECP
    Print "edge done"
    Arc P3, P1 ECP
    Print "arc done"
Fend
