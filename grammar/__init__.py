"""The SPEL+ grammar, shipped as package data (spel.grammar)."""
