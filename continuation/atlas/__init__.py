"""Atlases: one analysis per parameter point, written incrementally and resumable, with progress."""
