"""Small bounded memo tables for values that are pure functions of their key (the bytes of an array, say):
remembering such a value changes no result, only how often it is computed."""
from __future__ import annotations

#: Entries a table holds before it is emptied (the hot keys come straight back).
SIZE = 64


def remember(table: dict, key, compute):
    """``table[key]``, computed by ``compute()`` the first time it is asked; a full table is emptied first."""
    value = table.get(key)
    if value is None:
        if len(table) >= SIZE:
            table.clear()
        value = table[key] = compute()
    return value
