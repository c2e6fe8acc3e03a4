"""The signal pipeline, in the order the paper applies its steps: from a
trial's bus signals to the cases X (n_cases, n_channels, K_p) the classifiers see.

Imports nothing of `smc` outside this folder (tests/test_layers.py).

    episodes        cut a trial at its motor events; resample; smooth
    normalization   energy normalization (Eq. 4), centred or as printed; standardize
    features        one episode of a dataset as X (n_cases, n_channels, K_p), y
    salience        which channels are consistent from trial to trial
    characteristic  the characteristic signals of the categories (Eqs. 3-5)
    signal_sets     the channel sets of Table 2
    frames          S1's position relative to the fixation target
    split_features  everything fitted inside each training split
"""
