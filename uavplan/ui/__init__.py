"""Notebook widgets (ipywidgets); import the library, never imported by it."""
