"""Whole-system tools: the pure-Python closed loop (plant + controller + FDD) and the Monte Carlo campaign."""
