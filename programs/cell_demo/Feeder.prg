#include "Globals.inc"
' The second task: a feeder that puts a part on the pickup each time the robot asks for one.

Function feeder
    Do
        Wait MemSw(FEED_REQUEST) = On Or gStop
        If gStop Then Exit Do
        Wait 0.2                 ' the feeder takes 0.2 s to deliver
        gFed = gFed + 1
        MemOff FEED_REQUEST
        SetSw PART_PRESENT, On
    Loop
    Signal 2
Fend
