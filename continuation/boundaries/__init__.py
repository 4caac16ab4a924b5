"""Two-parameter stability boundaries: the pseudo-arclength tracer, its start points, and the
scans and region maps built on it."""
