"""
Whole-system tools.

The pure-Python closed loop (plant + controller + FDD) and the Monte Carlo campaign.
"""
