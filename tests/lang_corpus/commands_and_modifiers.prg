Function GetName$(id As Integer) As String
    GetName$ = "part" + Str$(id)
Fend
Function main()
    String strArr$(10), strData$
    Integer i
    Go P1 CP ! D50; On 1 !
    Go P1 !D10; Print "x"; D90; Off 1!
    Jump P(i) C0 LimZ -50
    Go P1@1
    Pass P1, On 2, P2 -X(5), Off 2, P(3)
    Curve "c1", O, 0, 4, P(1:4), P(a:b)
    If(i > 1) Then Print(i)
    If Not(i) Then Wait(1)
    CP On
    CP Off
    LimZ -50
    Arch 0, 20, 20
    ECP 1
    Go Here :Z(-10)
    Pulse 0, 0, 0, 0
    Go Pulse(0, 0, 0, 0)
    OpenNet #201 As Server
    WaitNet #201, 5
    Input #201, strData$
    ParseStr strData$, strArr$(), ","
    Print #201, "OK",
    SpeedFactor 50
    Jump P1 Sense
    If JS Then Print "stopped"
    Till Sw(2) = On
    Go P1 Till
    Curve "c1", O, 0, 4, P1, P2
    CVMove "c1"
    Jump3 P1, P2, P3
    Jump3CP P1, P2, P3 C2
    BGo XY(10, 0, 0, 0)
    TMove XY(0, 0, -10, 0)
    Print In(0) And &H01
    Print GetName$(3)
    x = LimZ(0)
    On 1, 0.5, 1
    Off 1, 0.5
    Reset Error
    Cls
    Call noArgs()
    noArgs()
    Print Hand(P1) = Lefty
    Local 1, P1:P11, P2:P12
    Go P1 /L /B /NF /J4F1 /J6F2
    Print "a";
    Pallet 1, P1, P2, P3, 5, 1
    Jump Pallet(1, 2) -TLZ(10) C1 ! D80; MemOn 3 !
    i = i + 1 ' comment
    Move P1 +X(1) -X(2) +Y(3) ROT
    Arc3 P2, P3 CP
Fend
Function noArgs
Fend
