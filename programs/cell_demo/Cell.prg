#include "Globals.inc"
' Robot motions of the cell (Go, Move, Arc, Arc3 only).

Function pickPart(n As Integer)
    MemOn FEED_REQUEST
    Wait Sw(PART_PRESENT) = On, 1
    If TW Then
        MemOff FEED_REQUEST
        Error ER_NO_PART
    EndIf
    Go pickup +Z(30)
    Move pickup
    On VACUUM
    Move pickup +Z(30)
    SetSw PART_PRESENT, Off     ' the part has left the pickup
    Go Pallet(1, n) +Z(30)
    Move Pallet(1, n)
    Off VACUUM
    Move Pallet(1, n) +Z(30)
    Print "part ", n, " at ", MM(CX(Pallet(1, n))), ", ", MM(CY(Pallet(1, n)))
Fend

Function inspect
    Go home
    Arc inspect_mid, inspect_end
    Arc3 inspect_mid, home
    Print "inspected at ", MM(CX(Here)), ", ", MM(CY(Here)), ", ", MM(CZ(Here))
Fend
