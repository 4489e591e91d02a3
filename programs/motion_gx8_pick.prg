' Pick and place on an Epson GX8-C452S (SCARA): parts picked from a 3 x 2 pallet and placed on a conveyor spot.
'
' Jump with an arch (C2) and a LimZ gate height, a suction output switched by parallel processing at the
' start of the descent, Speed/Accel with their depart and approach values, and Pass over a via point home.

Function main
    Integer i
    Motor On
    Power High
    Speed 60, 40, 30
    Accel 60, 60, 50, 50, 40, 40
    Arch 2, 15, 20
    LimZ -10

    Pallet 1, XY(250, 150, -120, 0), XY(330, 150, -120, 0), XY(250, 230, -120, 0), 3, 2
    P10 = XY(300, -180, -90, 90) /R     ' the conveyor spot
    P11 = XY(380, 0, -30, 0) /R         ' a via point on the way home

    Go XY(350, 0, -20, 0) /R
    For i = 1 To 6
        Jump Pallet(1, i) C2 !D90; On 1!       ' suction on just before the pick descent ends
        Wait 0.1
        Jump P10 C2 LimZ -20 !D95; Off 1!
        Wait 0.05
        Print "placed part ", i, " at ", ElapsedTime(), " s"
    Next i
    Pass P11, XY(350, 0, -20, 0) /R
    Print "cycle done"
Fend

Function ElapsedTime As Double
    ElapsedTime = Tmr(0)
Fend
