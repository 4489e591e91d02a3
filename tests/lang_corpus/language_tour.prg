#include "Globals.INC"
' Main program of a pick and place cell
'' double comment
Global Integer g_parts, g_errors
Global Preserve Double g_cycle(10)
Integer m_count
String m_name$
Declare MyDll_Add, "mystuff.dll", "Add", (a As Integer, b As Integer) As Integer

Function main
    Integer i, j, k, 数量
    Real r
    Double d
    String s$, t$
    Boolean ok
    Byte b
    Long big
    OnErr GoTo errHandler
    Motor On; Power High
    Speed 50; Accel 50, 50;
    SpeedS 200; AccelS 1000, 1000
    Tool 1
    i = &HFF + &B1010 + .010
    r = 1 / 3
    d = 1 / 3.0
    If i > 3 Then Print "big" Else Print "small"
    If i > 3 Then i = 1; j = 2 Else i = 2; j = 3
    If Sw(8) = On Then
        Go 取料点 +Z(50)
    ElseIf Sw(9) Then
        Move C2
    Else
        Jump P1 C0 LimZ -10
    EndIf
    For i = 1 To 10 Step 2
        If i = 5 Then Exit For
    Next i
    For j = 10 To 1 Step -1
    Next
    Do While True
        Wait 0.1
        k = k + 1
        If k > 3 Then Exit Do
    Loop
    Do
        k = k - 1
    Loop Until k <= 0
    While k < 5
        k = k + 1
    Wend
    Select i
        Case 1, 2
            Print "one or two"
        Case 3
            Print "three"
        Default
            Print "other"
    Send
    Select True
        Case Sw(10) = On
            Print "sw10"
    Send
    GoSub sub1
    Call doWork(1, 2)
    doWork 3, 4
    doWork(5, 6)
    Call noArgs
    ok = isReady()
    If Not isReady Then Print "not ready"
    Print "a", "b"; Print "c",
    Print #1, "file line ", i
    Print
    Input #1, s$
    Line Input #1, t$
    Input s$
    Xqt 2, monitor, NoPause
    Xqt monitor2(1, 2)
    Xqt 9, JointTorqueMonitor(), Normal
    Halt 2
    Resume 2
    Quit 2
    Quit All
    Signal 1
    WaitSig 1, 5
    SyncLock 1, 2
    SyncUnlock 1
    Trap 1, Sw(8) = On GoTo trapLabel
    Trap 2, Sw(9) = On Call trapFunc
    Trap 3, Sw(10) = 1 Xqt trapTask
    Trap 1
    Wait Sw(8) = On, 5
    If TW Then Print "timed out"
    Wait MemSw(1) = On And Sw(2) = Off
    On 1, 0.5; Off 2; On gripper; MemOn 3; MemOff 3
    Out 1, &HFF; OutW 2, 1000; MemOut 1, 5
    Oport(1)
    P1 = XY(100, 200, 300, 0, 90, 0) /R /A /NF /J4F0 /J6F1
    P2 = P1 +X(10) -Y(20) :Z(-5) +TLZ(5) @1
    P3 = 300, 200, -50, 100/L
    P4 = P1 /1
    P(i + 1) = P1 + P2
    CX(P1) = 25.34
    CY(pick) = CY(P2) + 5
    Here P5
    P6 = Here
    PDel 5, 6
    If PDef(P5) Then Print "defined"
    Pallet 1, P10, P11, P12, 3, 4
    Pallet Outside, 2, P10, P11, P12, P13, 3, 4
    P7 = Pallet(1, 5)
    P8 = Pallet(1, 2, 3)
    LoadPoints "robot1.pts"
    SavePoints "out.pts"
    VRun seq1
    VGet seq1.blob01.Found, found
    VSet seq1.blob01.Threshold, 30
    GSet frmMain.btnStart.Enabled, True
    Cnv_RQueue 1, 2
    Redim a(20)
    Redim Preserve a(30)
    r = Sin(DegToRad(30)) + Cos(0) + Tan(0) + Atan(1) + Atan2(1, 1) + Sqr(4) + Abs(-1) + Int(-5.1) + Fix(-5.1) + Sgn(-3)
    s$ = Left$("abc", 1) + Right$("abc", 1) + Mid$("abc", 2, 1) + UCase$("a") + LCase$("B") + Str$(12) + Chr$(65) + Hex$(255) + Trim$("  x ")
    i = Len(s$) + InStr(s$, "b") + Val("12") + Asc("A") + LShift(1, 4) + RShift(16, 2)
    s$ = FmtStr$(3.14159, "0.00")
    i = 7 Mod 3
    i = Not 1
    ok = (i > 1) And (j < 2) Or Not ok Xor False
    i = i And &HF0 Or 3
    d = 2 ^ 3
    Error 8001
    Tmr(0); TmReset 0
    t$ = Time$
    Exit Function
sub1:
    Print "in sub"
    Return
trapLabel:
    Print "trap"
errHandler:
    Print "Error ", Err, " ", ErrMsg$(Err), " line ", Erl, " task ", Ert, " axis ", Era
    EResume Next
Fend

Function doWork(ByVal a As Integer, ByRef b As Integer) As Integer
    doWork = a + b
Fend

Function noArgs
Fend

Function isReady As Boolean
    isReady = True
Fend

Function monitor
    Do
        Wait 1
    Loop
Fend

Function sumArray(ByRef arr() As Integer) As Long
    Integer n
    For n = 0 To UBound(arr)
        sumArray = sumArray + arr(n)
    Next n
Fend
