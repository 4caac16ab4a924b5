"""Roots of one characteristic function: arithmetic precision, Newton correctors, all zeros in a
box by the argument principle, and the shooting route for boundary problems."""
