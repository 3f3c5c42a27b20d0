"""Figures, drawn on `matplotlib.figure.Figure` objects (no global backend switch)."""
