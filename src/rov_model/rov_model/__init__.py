"""
The ROV of the paper as a vehicle description.

Model (1)-(3), thruster geometry and limits, vehicle.yaml; no middleware.
"""
