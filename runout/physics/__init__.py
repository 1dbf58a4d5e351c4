"""Pure physics: numpy functions and frozen dataclasses, SI units, no I/O.

Nothing here imports click, rich or yaml (a test enforces it).
"""
