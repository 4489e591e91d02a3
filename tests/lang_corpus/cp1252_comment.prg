' Größe und Maße: cp1252 encoded comment (µm, °)
Function main
    Real größe
    größe = 1.5
    Print "Maß: ", größe
Fend
