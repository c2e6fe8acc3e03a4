"""Today's peers beside the paper's methods (`isac_drake.smc.classifiers.peers`):
MiniRocket and 1-NN DTW on the same splits and per-split features, and
their section of the evaluation report, with aeon and without it.

The tests that run aeon skip where it is not installed (the `peers` extra);
the "not installed" path runs everywhere. numba compiles aeon's kernels on
first use (about 25 s on a cold cache, then cached beside aeon).
"""

import json
import sys

import numpy as np
import pytest

from isac_drake.smc import evaluation
from isac_drake.smc.classifiers import peers
from isac_drake.smc.intervals import NADEAU_BENGIO, WILSON_ONE_SPLIT
from isac_drake.smc.signals.split_features import SplitFeatures, fit_splits
from isac_drake.studies.paper_tables import report as evaluation_report
from isac_drake.studies.paper_tables.report import SIGNAL_SETS, EvaluationConfig, evaluate

from synthetic_trials import make_trial  # templates per category: separable

SETS = ("ft6", "ft6+xyz")


@pytest.fixture(scope="module")
def trials():
    return [make_trial(c, r) for c in (0, 10, -10) for r in range(16)]


def _needs_aeon():
    pytest.importorskip("aeon", reason=peers.NOT_INSTALLED)


def _table(trials, y, *, n_splits=6, seed=0):
    splits = evaluation.random_splits(y, 10, 5, n_splits=n_splits, seed=seed)
    features = fit_splits(trials, "stop", splits, set_names=SETS)
    return peers.peer_table(features, y, splits=splits, signal_sets=SETS, seed=seed)


def test_peers_separate_separable_categories_and_not_shuffled_labels(trials):
    _needs_aeon()
    y = np.array([t.category for t in trials])
    table = _table(trials, y)
    shuffled = _table(trials, np.random.default_rng(3).permutation(y))
    for key in peers.PEERS:
        for s in SETS:
            cell = table[key][s]
            assert cell.mean >= 0.9, (key, s)
            assert cell.ci95[0] <= cell.mean <= cell.ci95[1]
            assert cell.fit_s > 0 and cell.predict_s > 0
            assert np.sum(cell.confusion) == 6 * 15
            assert 0.1 <= shuffled[key][s].mean <= 0.6, (key, s)  # chance: 1/3


def test_peers_are_deterministic_for_a_seed(trials):
    _needs_aeon()
    y = np.array([t.category for t in trials])
    first, again = (_table(trials, y, n_splits=3, seed=5) for _ in range(2))
    for key in peers.PEERS:
        assert first[key]["ft6"].accuracies == again[key]["ft6"].accuracies


def test_minirocket_skips_episodes_shorter_than_its_kernels():
    _needs_aeon()
    rng = np.random.default_rng(0)
    y = np.repeat([0, 1, 2], 4)
    X = rng.normal(size=(12, 2, 5)) + y[:, None, None]
    splits = evaluation.random_splits(y, 3, 1, n_splits=2, seed=0)
    features = [SplitFeatures(X, ("a", "b"), 5, (), {"ab": ["a", "b"]})] * 2
    table = peers.peer_table(features, y, splits=splits, signal_sets=["ab"])
    assert "needs at least 9" in table["minirocket"]["ab"].skipped
    assert table["dtw_1nn"]["ab"].mean is not None


def test_reason_when_aeon_is_missing(monkeypatch):
    monkeypatch.setitem(sys.modules, "aeon", None)  # `import aeon` fails as if absent
    assert peers.unavailable_reason() == peers.NOT_INSTALLED
    assert not peers.available()


def _evaluate(trials, out, monkeypatch, **config):
    # the figures are tested with the CLI (test_smc_model); here only the peers
    monkeypatch.setattr(evaluation_report, "_figures", lambda *a, **k: [])
    cfg = EvaluationConfig(n_splits=3, curve_splits=2, noise_fractions=(0.0, 1.0), n_jobs=1,
                           **config)
    results = evaluate(trials, out, cfg, progress=lambda m: None)
    return results, json.loads((out / "results.json").read_text()), (out / "report.md").read_text()


def test_report_has_the_peers_table_and_results_json_their_cells(trials, tmp_path, monkeypatch):
    _needs_aeon()
    _, results, report = _evaluate(trials, tmp_path, monkeypatch, peer_splits=2)
    p = results["peers"]
    assert p["available"] and p["library"].startswith("aeon ")
    assert (p["n_splits"], p["n_train"], p["n_test"]) == (2, 30, 15)
    assert set(p["methods"]) == set(p["tables"]) == set(peers.PEERS)
    for key, row in p["tables"].items():
        assert list(row) == list(SIGNAL_SETS)
        for cell in row.values():
            assert 0.0 <= cell["ci95"][0] <= cell["mean"] <= cell["ci95"][1] <= 1.0
            assert cell["interval"] in (NADEAU_BENGIO, WILSON_ONE_SPLIT)
            assert cell["n_splits"] == len(cell["split_accuracies"]) == 2
            assert cell["fit_s"] > 0 and cell["predict_s"] > 0
    assert "## Today's methods on the same splits" in report
    assert report.index("### Table 6") < report.index("Today's methods") < report.index(
        "## Against the paper")
    for name in peers.PEERS.values():
        assert f"{name} fit" in report
    assert "best of the paper's five methods (ours)" in report


def test_without_aeon_the_report_says_so_in_one_line(trials, tmp_path, monkeypatch):
    monkeypatch.setattr(peers, "unavailable_reason", lambda: peers.NOT_INSTALLED)
    _, results, report = _evaluate(trials, tmp_path, monkeypatch)
    assert results["peers"] == {"available": False, "reason": peers.NOT_INSTALLED}
    line = "peers: aeon not installed: pip install 'isac_drake[peers]'"
    assert [ln for ln in report.splitlines() if "peers" in ln and "aeon" in ln] == [line]
    assert "Today's methods" not in report
    assert "### Table 2" in report and len(results["tables"]["lag0"]) == len(SIGNAL_SETS)
