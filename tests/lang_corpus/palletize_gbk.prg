' 码垛程序 (palletizing), GBK encoded with CRLF line endings
Integer 层数
Function main
    Integer 行, 列, k
    Motor On
    Pallet 1, 取料点, P11, P12, 4, 3
    For k = 1 To 12
        Jump Pallet(1, k) C2
        Move C2
        放料:
        Go 放料点 -TLZ(10) /L
    Next k
    If 层数 > 0 Then GoTo 放料
    Print "完成"
Fend
