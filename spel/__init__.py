"""spel: an emulator for Epson RC+ SPEL+ programs."""
__version__ = "0.1.0"
