"""The subspace classifier (the paper's Eq. 13, Table 5): the observed energy
inside each category's characteristic subspace. Common part: `templates`.

Pure numpy + scikit-learn: no pydrake.
"""

from __future__ import annotations

import numbers

import numpy as np

from isac_drake.smc.templates import TemplateClassifier

__all__ = ["SvdSubspace"]


class SvdSubspace(TemplateClassifier):
    """Projection onto each category's characteristic subspace (Eq. 13).

    The N characteristic channels of class theta span a subspace of R^K of
    dimension <= N. The SVD chi^theta = U Sigma V^T (chi as N x K) gives an
    orthonormal basis of it: the rows v_1..v_r of V^T whose singular values
    exceed ``tol`` times the largest (at most ``rank`` of them). Each
    energy-normalized observed channel S_i is projected onto that basis,

        W_theta(i, j) = <S_i, v_j>              (W = S V_r^T, N x r)
        Psi_theta     = sum_i sum_j W_theta(i, j)^2      (Eq. 13)

    Psi_theta is the observed energy that lies in the subspace (the paper does
    not spell W out; this is its Figure 4). ``decision_function`` returns
    Psi_theta / N, the mean fraction of each channel's energy inside the
    subspace, in [0, 1].

    Fitted ``basis_`` has shape ``(n_classes, min(N, K), K)`` with unused rows
    zero (so the projections of a rank-deficient class are simply fewer);
    ``ranks_`` and ``singular_values_`` hold r and Sigma per class.

    Parameters
    ----------
    rank : int or None, default None
        Keep at most this many basis vectors per class (the largest singular
        values); None keeps all above the tolerance.
    tol : float, default 1e-10
        Relative singular value tolerance: v_j is kept if
        sigma_j > tol * sigma_max.
    """

    def __init__(self, rank=None, tol=1e-10):
        self.rank = rank
        self.tol = tol

    def _check_params(self):
        r = self.rank
        if r is not None and (isinstance(r, (bool, np.bool_))
                              or not isinstance(r, numbers.Integral) or r < 1):
            raise ValueError(f"rank must be None or an int >= 1; got {r!r}")
        t = self.tol
        if (isinstance(t, (bool, np.bool_)) or not isinstance(t, numbers.Real)
                or not np.isfinite(t) or t < 0):
            raise ValueError(f"tol must be a finite float >= 0; got {t!r}")

    def _derive(self):
        chi = self.characteristic_
        n_classes, N, K = chi.shape
        m = min(N, K)
        basis = np.zeros((n_classes, m, K))
        sv = np.zeros((n_classes, m))
        ranks = np.zeros(n_classes, dtype=int)
        for c in range(n_classes):
            _, s, vt = np.linalg.svd(chi[c], full_matrices=False)
            sv[c] = s
            r = int(np.sum(s > self.tol * s[0])) if s[0] > 0 else 0
            if self.rank is not None:
                r = min(r, int(self.rank))
            basis[c, :r] = vt[:r]
            ranks[c] = r
        self.basis_ = basis
        self.singular_values_ = sv
        self.ranks_ = ranks

    def projections(self, X):
        """W_theta of Eq. 13 per case and class: ``(n, n_classes, N, min(N, K))``
        (columns beyond ``ranks_[c]`` are zero)."""
        return np.einsum("nik,cjk->ncij", self._observed(X), self.basis_)

    def _scores(self, S):
        W = np.einsum("nik,cjk->ncij", S, self.basis_)
        return np.einsum("ncij,ncij->nc", W, W) / self.n_channels_
