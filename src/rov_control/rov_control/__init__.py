"""
Backstepping controller, reference with freeze/hold, allocation (4)-(5), controller node.

The trajectory-tracking controller, its reference generator with freeze/hold, the constrained
control allocation (4)-(5) and the controller node.
"""
