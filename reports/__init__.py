"""Figures and tables of the thesis, built from computed data."""
