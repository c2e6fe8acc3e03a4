"""The SMC learning core. Pure numpy/scipy/scikit-learn: never imports pydrake.

Signals, in the order the paper applies the steps:
    episodes        cut a trial at its motor events; resample; smooth
    normalization   energy normalization (Eq. 4), centred or as printed
    features        one episode of a dataset as X (n_cases, n_channels, K_p), y
    salience        which channels are consistent from trial to trial
    characteristic  the characteristic signals of the categories (Eqs. 3-5)
    signal_sets     the channel sets of Table 2
    frames          S1's position relative to the fixation target
Classifiers (`classifiers.METHODS`): templates (common part), correlation
(Eqs. 9-12), subspace (Eq. 13), mlp; input_validation.
The model: model (SmcModel, learn), model_file (HDF5), events (learned
sensory events), motor_program, local_templates (lag0 per teaching
position, blended at the fixation target); reflex/ (the supervisor's
verdict: the misalignment estimate with its interval, the acceptance
windows from outcomes, fusion and the decision); evaluation (Tables 2-6,
Figures 6-7, the estimate's verdict beside them), split_features
(everything fitted inside each training split), intervals (Wilson,
Nadeau-Bengio).
"""
