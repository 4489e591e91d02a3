#include "globals.INC"
' The main task: fill a 3 x 2 tray from the pickup, inspect, then stop the feeder.

Function main
    Integer i
    OnErr GoTo failed
    Motor On
    Power High
    Speed 50; Accel 50, 50
    SpeedS 200; AccelS 1000, 1000
    Pallet 1, tray1, tray2, tray3, 3, 2
    Xqt 2, feeder, NoPause
    Go home
    TmReset 0
    For i = 1 To PARTS
        pickPart i
        gPicked = gPicked + 1
    Next i
    Print "picked ", gPicked, " of ", gFed, " fed"
    inspect
    gStop = True
    WaitSig 2
    Print "feeder stopped"
    pickPart PARTS + 1          ' no part comes any more: the error handler reports it
    Print "done"
    Exit Function
failed:
    Print "error ", Err, " at line ", Erl, ": ", ErrMsg$(Err)
    EResume Next
Fend
