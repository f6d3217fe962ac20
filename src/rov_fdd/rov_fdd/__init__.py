"""
Fault detection and diagnosis.

Sliding mode observer detector (6)-(10), null-space active fault diagnosis (11), Goertzel isolation
(15), fault identification, FDD supervisor; their nodes.
"""
