"""The paper's results on a teleoperated dataset (`isac-smc evaluate`):
Tables 2-6 and Figures 6-7, the report (`report`) and its figures (`figures`).

Imports the study's shared modules only, no other study (tests/test_layers.py).
"""
