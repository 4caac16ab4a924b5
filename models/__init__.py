"""Symbolic model definitions (sympy) for the thesis' models and for users' own."""

from models.registry import all_models, get

__all__ = ["all_models", "get"]
