"""The evaluation report's section on today's methods beside the paper's:
MiniRocket and 1-NN DTW on the tables' splits (`run_peers`), and its text."""

from __future__ import annotations

import time

from isac_drake.smc import evaluation
from isac_drake.smc.classifiers import peers
from isac_drake.smc.intervals import WILSON_ONE_SPLIT
from isac_drake.studies.paper_tables import figures


def run_peers(features, y, *, splits, signal_sets, peer_splits: int | None, seed: int,
              progress) -> dict:
    """results.json's "peers": MiniRocket and 1-NN DTW on the tables' first
    `peer_splits` splits (None: all) and their features, or why they did not run."""
    n = len(splits) if peer_splits is None else min(peer_splits, len(splits))
    reason = peers.unavailable_reason() if n > 0 else f"not run (peer_splits = {n})"
    if reason:
        progress(f"peers: {reason}")
        return {"available": False, "reason": reason}
    progress(f"peers: {', '.join(peers.PEERS.values())}, {n} splits x {len(signal_sets)} "
             "signal sets")
    started = time.perf_counter()
    tables = peers.peer_table(features[:n], y, splits=splits[:n], signal_sets=signal_sets,
                              seed=seed)
    return {"available": True, "library": peers.library_version(), "n_splits": n,
            "n_train": len(splits[0].train), "n_test": len(splits[0].test),
            "methods": {k: {"name": peers.PEERS[k], "params": peers.peer_params(k)}
                        for k in tables},
            "tables": {k: {s: c.as_dict() for s, c in row.items()} for k, row in tables.items()},
            "seconds": round(time.perf_counter() - started, 2)}


def peers_markdown(peer_results: dict, tables: dict) -> list[str]:
    """The peers' section: one line when they did not run, else their
    accuracy beside the best of the paper's five per signal set, and their
    times."""
    if not peer_results.get("available"):
        return [f"peers: {peer_results.get('reason', peers.NOT_INSTALLED)}", ""]
    n_table_splits = next(iter(next(iter(tables.values())).values()))["n_splits"]
    keys = list(peer_results["tables"])
    sets = list(next(iter(peer_results["tables"].values())))
    names = [peer_results["methods"][k]["name"] for k in keys]
    warm = sum(c["warm_up_s"] for row in peer_results["tables"].values() for c in row.values())
    lines = [
        "## Today's methods on the same splits", "",
        "MiniRocket (Dempster, Schmidt and Webb 2021: 10,000 random convolution kernels, a "
        "ridge classifier) and 1-NN DTW (the nearest training trial under dynamic time "
        f"warping, full window, multivariate as dependent DTW), from {peer_results['library']}, "
        f"on {_which_splits(peer_results['n_splits'], n_table_splits)} of the tables' "
        "splits, with the same features (each split's K_p, smoothing, standardization, "
        "salient set), the same signal sets and the same 95 % intervals (* as above). Best "
        "of the paper's five methods: the highest mean of Tables 2-6 on that set.", "",
        "| signal set | " + " | ".join(f"{n} | 95 % interval" for n in names)
        + " | best of the paper's five methods (ours) |",
        "|---|" + "---|---|" * len(keys) + "---|"]
    for s in sets:
        cells = [_peer_accuracy(peer_results["tables"][k][s]) for k in keys]
        lines.append(f"| {s} | " + " | ".join(cells) + f" | {_best_paper_method(tables, s)} |")
    lines += ["", f"Mean wall time of one split's fit ({peer_results['n_train']} training "
              f"trials) and predict ({peer_results['n_test']} test trials) [ms], in this "
              "process, one split after the other, after one untimed fit and predict per "
              f"cell (numba compiles or loads its cache there: {warm:.1f} s in all). The "
              f"peers took {peer_results['seconds']} s of the evaluation.", "",
              "| signal set | " + " | ".join(f"{n} fit | {n} predict" for n in names) + " |",
              "|---|" + "---|---|" * len(keys)]
    for s in sets:
        cells = [_peer_times(peer_results["tables"][k][s]) for k in keys]
        lines.append(f"| {s} | " + " | ".join(cells) + " |")
    return lines + [""]


def _which_splits(n: int, of: int) -> str:
    return f"all {n}" if n == of else f"the first {n} (of {of}, `peer_splits`)"


def _peer_accuracy(cell: dict) -> str:
    """'mean | interval' of a peer's cell (or why it did not run)."""
    if cell.get("skipped"):
        return f"not run: {cell['skipped']} | -"
    mark = " *" if cell["interval"] == WILSON_ONE_SPLIT else ""
    return (f"{100 * cell['mean']:.2f} % | {100 * cell['ci95'][0]:.1f}-"
            f"{100 * cell['ci95'][1]:.1f} %{mark}")


def _peer_times(cell: dict) -> str:
    if cell.get("skipped"):
        return "- | -"
    return f"{1000 * cell['fit_s']:.1f} | {1000 * cell['predict_s']:.1f}"


def _best_paper_method(tables: dict, signal_set_name: str) -> str:
    """E.g. '97.33 % (cross-correlation, lag 0)'."""
    method = max((m for m in tables if m in evaluation.PAPER),
                 key=lambda m: tables[m][signal_set_name]["mean"])
    return (f"{100 * tables[method][signal_set_name]['mean']:.2f} % "
            f"({figures.METHOD_NAMES[method]})")
