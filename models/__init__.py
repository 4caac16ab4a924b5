"""Symbolic model definitions (sympy) for the thesis' models and for users' own."""
