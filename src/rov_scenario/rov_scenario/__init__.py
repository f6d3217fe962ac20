"""
Scenarios.

Initial state, marine current, faults W(t), disturbances and reference of a mission, the bundled
scenarios, and the fault schedule that the simulator and the fault emulator apply.
"""
