"""Backstepping trajectory-tracking controller, reference generator with freeze/hold, constrained control allocation (4)-(5); controller node."""
