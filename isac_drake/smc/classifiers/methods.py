"""Category estimation (section 4 of the paper): the five scikit-learn
classifiers that compare an observed episode with the categories, by short
name (`METHODS`), and the conventions they all keep.

The methods: the template classifiers compare an observed episode with
per-category characteristic signals (`templates`: the common part and
Eqs. 3-5; `correlation`: Eqs. 9-12; `subspace`: Eq. 13); `mlp` is the
neural network. Pure numpy/scipy + scikit-learn: never imports pydrake.

Data layout
-----------
``X`` has shape ``(n_cases, n_channels, n_timepoints)`` = ``(n, N, K)``: one
episode per case, already duration-normalized (every case of an episode has
the same K samples). Labels ``y`` are any sortable hashable class labels
(ours: the wrist roll in degrees, 0, 10, -10); ``classes_`` is
``np.unique(y)`` and every ``decision_function`` column follows that order.
``decision_function`` always returns ``(n_cases, n_classes)``, also for two
classes (unlike scikit-learn's binary convention), and larger means "more like
this class": ``predict`` is the argmax (ties go to the first class). Inputs
are checked by `input_validation`.

Export without pickle
---------------------
Every estimator has ``to_arrays()`` (fitted state as a flat dict of numpy
arrays and Python scalars, e.g. for HDF5 datasets/attributes) and the
classmethod ``from_arrays(params, arrays)``, where ``params`` is
``get_params()``; the rebuilt estimator gives bit-identical decisions::

    arrays = model.to_arrays(); params = model.get_params()
    same = type(model).from_arrays(params, arrays)
"""

from __future__ import annotations

from isac_drake.smc.classifiers.correlation import (
    CorrLessAutoCorrelation, Lag0Correlation, MaxLagCorrelation)
from isac_drake.smc.classifiers.mlp import MlpClassifier
from isac_drake.smc.classifiers.subspace import SvdSubspace

__all__ = ["METHODS"]

METHODS = {
    "lag0": Lag0Correlation,
    "maxlag": MaxLagCorrelation,
    "corr_less_auto": CorrLessAutoCorrelation,
    "svd": SvdSubspace,
    "mlp": MlpClassifier,
}
"""The paper's five category estimators (Tables 2-6), by short name."""
