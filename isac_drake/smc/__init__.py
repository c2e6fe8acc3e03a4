"""The SMC learning core. Pure numpy/scipy/scikit-learn: never imports pydrake.

Subpackages, each importing only the ones listed (tests/test_layers.py):
    signals/      the signal pipeline, in the paper's order            (nothing else)
    classifiers/  the paper's five methods and their peers             (signals, intervals)
    reflex/       the reflex's estimate, windows and verdict           (signals)
At the top, built on them: model (SmcModel, learn), model_file (HDF5), events
(learned sensory events), motor_program, evaluation (Tables 2-6, Figures
6-7, the estimate's verdict beside them), intervals (Wilson, Nadeau-Bengio).
"""
