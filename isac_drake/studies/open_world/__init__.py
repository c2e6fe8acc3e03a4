"""The open-world study: teaching at poles on a grid, grasping at held-out
poles; its run (`run`), report section (`report`) and map (`figures`).

Imports the study's shared modules only, no other study (tests/test_layers.py).
"""
