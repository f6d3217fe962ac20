"""
Evaluation without middleware.

The pure-Python closed loop (plant + controller + FDD), the Monte Carlo campaign, its scoring and
report, and the FDD calibration.
"""
