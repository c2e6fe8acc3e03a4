"""The paper's results on a teleoperated dataset (`isac-smc evaluate`):
Tables 2-6 and Figures 6-7, the report (`report`), its figures (`figures`) and
the section on today's methods beside the paper's (`peers_section`).

Imports the study's shared modules only, no other study (tests/test_layers.py).
"""
