"""The leaning pole (`isac-smc lean-world`): teaching on a jig, then what
aiming, the camera's lean fit and the learned reflex each buy, on the same draws.

Imports the study's shared modules only, no other study (tests/test_layers.py).
"""
