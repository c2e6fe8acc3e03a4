"""The whole study on built-in defaults (`isac-smc experiment`): its run
(`run`), its report (`report`) and the fixed-pole autonomy's figures (`figures`).

May import every other study and the shared modules (tests/test_layers.py).
"""
