"""Trace tools: formats, diff, plot, cycle-time report."""
