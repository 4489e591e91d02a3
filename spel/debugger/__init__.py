"""Step-through debugger: the tracing core (:mod:`.core`), the terminal command loop of ``spel debug``
(:mod:`.repl`) and the core driven from another thread for servers and editors (:mod:`.threaded`). The Command
Window engine is :mod:`spel.console`."""
