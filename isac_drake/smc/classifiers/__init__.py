"""The paper's category estimators and their peers, as scikit-learn estimators
over X (n_cases, n_channels, n_timepoints): `methods.METHODS` by short name.

May import `smc.signals` and `smc.intervals`, never `smc.reflex` or the model
(tests/test_layers.py).

    methods           the five by name, and the conventions they all keep
    templates         the template classifiers' common part (Eqs. 3-5)
    correlation       lag 0, max over lags, less autocorrelation (Eqs. 9-12)
    subspace          SVD (Eq. 13)
    mlp               the neural network
    local_templates   lag0's templates per teaching position, blended
    peers             MiniRocket and 1-NN DTW (the optional aeon extra)
    input_validation  the checks on X, y and exported arrays
"""
