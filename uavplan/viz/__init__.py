"""Figures (matplotlib) and 3D scenes (vedo); import the library, never imported by it."""
