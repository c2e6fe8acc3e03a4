"""Reach errors of every size, drawn and swept: their run (`run`), report
section (`report`) and figures (`figures`).

Imports the study's shared modules only, no other study (tests/test_layers.py).
"""
