"""Step-through debugger (tracing core, REPL) and command window."""
