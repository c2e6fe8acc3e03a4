"""The reflex's decision, from what the signals carry: a continuous estimate
of the reach's misalignment on every axis with a calibrated interval
(`estimator`), the grasp's acceptance window learned from the teaching
trials' outcomes (`window`), and the verdict that fuses successive
re-approaches and compares the interval with the window (`verdict`).

The supervisor inside the Drake diagram calls `verdict.decide` online; the
evaluation calls the same functions offline. Pure numpy + scikit-learn.
May import `smc.signals`, never the classifiers or the model (tests/test_layers.py).
"""
