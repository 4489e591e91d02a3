'******************************************************************
'* Vision guided pick with conveyor tracking (written in the style of real RC+ 7 projects)
'******************************************************************
#include "Globals.INC"

Declare ReadCfg, "cellcfg.dll", "ReadCfg", (ByRef buf$ As String, n As Long) As Boolean
Declare Beep, "kernel32.dll"

Global Integer gPickCount
Global Preserve Long gTotal
Real mOffset(2, 2, 2)

Function main()
	Boolean found, ok
	Real x, y, u, score
	Integer i, n, 视觉结果
	String toks$(10), line$

	OnErr GoTo ErrProc
	Motor On
	Power High
	Speed 80; Accel 80, 80; SpeedS 1000; AccelS 5000, 5000
	Weight 2, 100
	Inertia 0.01
	Fine 1000, 1000, 1000, 1000, 1000, 1000
	Arm 0; Tool 1
	TLSet 1, XY(0, 0, 120, 0, 0, 0)
	Local 1, (P1:P11), (P2:P12)
	Xqt 2, IOMonitor, NoPause
	Trap Emergency Call EStopHandler
	Trap Error Xqt ErrTask

	Do While True
		VRun FindParts
		VGet FindParts.Blob01.NumberFound, n
		VGet FindParts.Corr01.RobotXYU(1), found, x, y, u
		VGet FindParts.Corr01.Score, score
		VSet FindParts.Blob01.ThresholdHigh, 128
		If found = True And score > 0.75 Then
			P100 = XY(x, y, -150, u) /R
			Jump P100 +Z(20) C0 LimZ -20 ! D80; On VacuumOn !
			Move P100 :Z(-160) CP
			Wait Sw(VacOK) = On, 1.5
			If TW Then
				Print "vacuum timeout at ", CX(Here), ",", CY(Here)
				Error ER_VACUUM
			EndIf
			Jump PlaceBase +X(gPickCount Mod 4 * 25.5) +Y(Int(gPickCount / 4) * 25.5) LimZ -30
			Off VacuumOn; On Blow, 0.2
			gPickCount = gPickCount + 1; gTotal = gTotal + 1
		Else
			Wait 0.2
		Endif
		GSet frmMain.lblCount.Text, Str$(gPickCount)
		GGet frmMain.chkStop.Checked, ok
		If ok Then Exit Do
		Cnv_QueAdd 1, Here
		If Cnv_QueLen(1) > 5 Then Cnv_QueRemove 1, 0
	Loop
	ParseStr "a,b,c", toks$(), ","
	line$ = FmtStr$(3.14159, "0.000")
	Move P1 FC1 CF
	FSet FCS1.Fz_TargetForce, -5
	Exit Function

ErrProc:
	Print "Error ", Err, ": ", ErrMsg$(Err), " line ", Erl, " task ", Ert
	If Err = ER_VACUUM Then
		EResume Next
	EndIf
	OnErr GoTo 0
	EResume
Fend

Function IOMonitor
	Do
		If Sw(EStopIn) = On Then
			Quit All
		EndIf
		MemOut 0, In(0) And &HF
		Wait 0.05
	Loop
Fend

Function EStopHandler
	Off VacuumOn
Fend

Function ErrTask
	Print "error task"
Fend
