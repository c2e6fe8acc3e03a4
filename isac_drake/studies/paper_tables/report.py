"""The paper's evaluation on a dataset: Tables 2-6, Figures 6-7, the
characteristic signals and confusion matrices, and today's peers
(MiniRocket, 1-NN DTW: `smc.peers`, when aeon is installed) on the same
splits, into DIR/results.json, DIR/report.md and PNG figures."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from isac_drake.smc import evaluation
from isac_drake.smc.intervals import WILSON_ONE_SPLIT
from isac_drake.smc.model import DEFAULT_EPISODE, SmcModel, learn
from isac_drake.smc.reflex.labels import measured_misalignment
from isac_drake.smc.reflex.pre_contact import pre_contact_r2
from isac_drake.smc.signals.signal_sets import signal_set
from isac_drake.smc.signals.split_features import fit_splits
from isac_drake.studies.paper_tables import figures
from isac_drake.studies.paper_tables.peers_section import peers_markdown, run_peers

SIGNAL_SETS = ("ft6", "ft6+z", "ft6+xyz", "salient", "all")
PRE_GRASP = ("approach", "stop")
FREE_AIR = "servo"  # the reach: the hand in free air, before any contact


@dataclass
class EvaluationConfig:
    episode: str = DEFAULT_EPISODE
    n_train: int = 10  # R, training trials per category
    n_test: int = 5  # held-out trials per category (the paper: 5, 15 in all)
    n_splits: int = 50  # random splits for Tables 2-6
    curve_splits: int = 10  # for the noise and exemplar curves
    noise_fractions: tuple[float, ...] = tuple(np.round(np.arange(0, 1.01, 0.1), 2))
    seed: int = 0
    n_jobs: int = 2  # processes for the tables (this machine class has 2 cores)
    # MiniRocket and 1-NN DTW run on the first peer_splits splits (None: all;
    # 0: none). Their interval (Nadeau-Bengio) is t_{J-1} sqrt((1/J +
    # n_test/n_train) s^2): at n_test/n_train 1/2, 20 splits give one about
    # 7 % wider than 50 do. In the study of 2026-12-22 the peers took 52 s
    # instead of 76 s (their warm-up is the same), their means moved by at
    # most 0.025 and their intervals by -4 % to +19 % in width.
    peer_splits: int | None = 20


def evaluate(trials, out_dir, config: EvaluationConfig | None = None, *,
             model: SmcModel | None = None, progress=print) -> dict:
    """The paper's Tables 2-6 and Figures 6-7 on `trials` into `out_dir`
    (results.json, report.md, PNGs); `model` gives the layout (default:
    learned from the trials). Returns the results."""
    config = config if config is not None else EvaluationConfig()
    trials = list(trials)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    model = model or learn(trials, episode=config.episode)
    model.check_channels(trials[0].channel_names)
    episode = model.classifier_episode
    if episode not in PRE_GRASP:
        raise ValueError(f"episode {episode!r} is not before the grasp ({', '.join(PRE_GRASP)})")
    y = np.array([t.category for t in trials], dtype=int)
    names = list(model.channel_names)
    splits = evaluation.random_splits(y, config.n_train, config.n_test, n_splits=config.n_splits,
                                      seed=config.seed)
    # K_p and the salient channels of each split from its training trials only
    features = fit_splits(trials, episode, splits, set_names=SIGNAL_SETS, smooth=model.smoothed)
    progress(f"Tables 2-6: {len(splits)} splits x {len(SIGNAL_SETS)} signal sets x 5 methods")
    tables = evaluation.accuracy_table(features, y, splits=splits, signal_sets=SIGNAL_SETS,
                                       n_jobs=config.n_jobs)
    progress("the estimate-based verdict on the same splits")
    tables[evaluation.ESTIMATE] = evaluation.estimate_table(
        features, y, [measured_misalignment(t)[0] for t in trials], splits=splits,
        signal_sets=SIGNAL_SETS, n_jobs=config.n_jobs)
    progress("the same methods on the servo episode's F/T (free air, before any contact)")
    free_air = evaluation.accuracy_table(
        fit_splits(trials, FREE_AIR, splits, set_names=("ft6",), smooth=model.smoothed), y,
        splits=splits, signal_sets=("ft6",), n_jobs=config.n_jobs)
    pre_contact = pre_contact_r2(trials, [measured_misalignment(t) for t in trials],
                                 seed=config.seed)
    curve_X = [f.X[:, f.columns("ft6+xyz")] for f in features[:config.curve_splits]]
    curve_splits = splits[:config.curve_splits]
    progress("Figure 6: noise curves")
    noise = evaluation.noise_curves(curve_X, y, curve_splits,
                                    fractions=config.noise_fractions, seed=config.seed)
    progress("Figure 7: exemplar curves")
    exemplars = evaluation.exemplar_curves(curve_X, y, curve_splits, seed=config.seed)
    svd = evaluation.svd_diagnostics(curve_X, y, curve_splits)
    peer_results = run_peers(features, y, splits=splits, signal_sets=SIGNAL_SETS,
                             peer_splits=config.peer_splits, seed=config.seed,
                             progress=progress)
    # shown sets: the model's (all trials); the tables use each split's own salient set
    sets = {s: signal_set(s, names, salient=model.salient[episode]) for s in SIGNAL_SETS}
    K_ps = [f.K_p for f in features]

    results = {
        "format": "isac_drake.smc_evaluation", "format_version": 1,
        "episode": episode, "n_trials": len(trials),
        "protocol": {"n_train_per_category": config.n_train, "n_test_per_category": config.n_test,
                     "n_splits": config.n_splits, "curve_splits": config.curve_splits,
                     "seed": config.seed, "K_p": model.lengths[episode],
                     "fitted_in_split": ["K_p", "salient"],
                     "interval": "Nadeau-Bengio corrected resampled t (95 %); Wilson on one "
                                 "split's test decisions where every split scored the same"},
        "splits": {"K_p": {"min": min(K_ps), "median": float(np.median(K_ps)),
                           "max": max(K_ps)},
                   "salient_fraction": {c: float(np.mean([c in f.salient for f in features]))
                                        for c in names}},
        "signal_sets": sets,
        "salient": {s: list(v) for s, v in model.salient.items()},
        "tables": {m: {s: c.as_dict() for s, c in row.items()} for m, row in tables.items()},
        "free_air": {m: {s: c.as_dict() for s, c in row.items()} for m, row in free_air.items()},
        "pre_contact": pre_contact,
        "paper": evaluation.PAPER,
        "noise": noise, "exemplars": exemplars, "svd": svd, "peers": peer_results,
    }
    results["figures"] = _figures(model, results, out)
    results["seconds"] = round(time.perf_counter() - started, 2)
    (out / "results.json").write_text(json.dumps(results, indent=1) + "\n")
    (out / "report.md").write_text(_markdown(results, model))
    return results


def _figures(model: SmcModel, results, out: Path) -> list[str]:
    names = list(model.channel_names)
    files = []
    for state in model.episode_states:
        path = out / f"characteristic_{state}.png"
        figures.plot_characteristic(model.characteristic[state], names,
                                    units=model.channel_units, salient=model.salient[state],
                                    episode=state, path=path)
        files.append(path.name)
    p = results["protocol"]
    n = min(p["curve_splits"], p["n_splits"])
    figures.plot_noise(results["noise"], out / "noise.png", chance=1 / len(model.categories),
                       splits=n, of=p["n_splits"])
    figures.plot_exemplars(results["exemplars"], out / "exemplars.png", splits=n,
                           of=p["n_splits"])
    figures.plot_confusions(results["tables"], model.categories, signal_set="ft6+xyz",
                            path=out / "confusion.png")
    return files + ["noise.png", "exemplars.png", "confusion.png"]


def _markdown(results, model: SmcModel) -> str:
    p = results["protocol"]
    below = below_paper(results["tables"])
    lines = [
        "# SMC category estimation: the paper's Tables 2-6 and Figures 6-7", "",
        f"{results['n_trials']} teleoperated trials. Every table uses the "
        f"**'{results['episode']}'** "
        "episode: the hand resting against the pole after the approach, before the fingers "
        "close, so the classification uses only what the robot can know before it grasps.",
        f"Protocol: characteristic signals (or the MLP) from R = {p['n_train_per_category']} "
        f"training trials per category, tested on {p['n_test_per_category']} held-out trials per "
        f"category, over {p['n_splits']} random splits. Everything fitted is fitted on each "
        "split's training trials only: the episode length K_p (their median episode length: "
        f"{_k_range(results['splits']['K_p'])} samples over the splits; the model's, from all "
        f"trials, is {p['K_p']}), the salient channels (the `salient` set) and the classifiers.",
        "",
        "The 95 % interval is the corrected resampled t interval of Nadeau and Bengio (2003): "
        "the splits reuse the same trials, so the variance of the split accuracies is "
        "multiplied by 1/J + n_test/n_train (J splits), not 1/J, with a t of J - 1 degrees of "
        "freedom. Where every split scored the same (zero variance) it is instead the Wilson "
        "interval of one split's test decisions at that accuracy (marked *): resplitting the "
        "same trials cannot make a result surer than one split of them.", "",
        "Signal sets: " + "; ".join(f"`{s}` = {', '.join(c)}"
                                    for s, c in results["signal_sets"].items()),
        "(the paper's 9-dimension set is F/T plus position; its text names Y and Z, which makes "
        "8: we add X, Y and Z).", "",
        tables_markdown(results["tables"], list(results["signal_sets"])),
        *_free_air_markdown(results),
        *_estimate_note(results["tables"]),
        *peers_markdown(results["peers"], results["tables"]),
        "## Against the paper", "",
    ]
    if below:
        lines += ["The paper's figure is **not met** in:", ""] + [f"- {b}" for b in below] + [""]
    else:
        lines += ["The paper's figure is **met** by every method on every signal set.", ""]
    lines += _svd_markdown(results["svd"], p["curve_splits"])
    lines += [
        "## Figures", "",
        "Characteristic signals per episode: each channel centred and divided by its energy, so "
        "the curves have no unit (the channel's raw unit is in its panel title); channels that "
        "stayed constant in every trial of the episode are named above the panels, not drawn.",
        "",
        *[f"![characteristic signals, {s}](characteristic_{s}.png)\n"
          for s in model.episode_states],
        "![noise](noise.png)", "",
        "Figure 6: noise of 0-100 % of the signal energy added to the characteristic signals "
        "(circles), as the paper did (for the MLP, to its training cases), and to the observed "
        "signals (squares); a panel per method, signal set ft6+xyz. Flat curves are what this "
        "noise does here: it is white, drawn independently at each of an episode's "
        f"K_p = {p['K_p']} samples per channel, and a correlation over them "
        "averages it down by about the square root of their number, while what confuses the "
        "categories is the trials' own spread, which added noise leaves as it is. (Noise "
        "correlated in time, a drift or a bias, would test the methods harder; it is not "
        "drawn here.)", "",
        "![exemplars](exemplars.png)", "",
        "Figure 7: accuracy of the lag-0 correlation against the number of exemplars per "
        "category used for the characteristic signals: best, random and worst choices.", "",
        _curves_note(p),
        "![confusion](confusion.png)", "",
        "Confusion matrices of the ft6+xyz set, summed over the splits (rows: true roll).", "",
        "## Salient signals per episode", "",
    ]
    for state, names in results["salient"].items():
        lines.append(f"- {state}: {', '.join(names) if names else '(none)'}")
    chosen = {c: f for c, f in results["splits"]["salient_fraction"].items() if f > 0}
    lines += ["", "These are the model's, from all trials. The tables' `salient` set is chosen "
              "anew in each split from its training trials; the fraction of splits that chose "
              "each channel: " + (", ".join(f"{c} {100 * f:.0f} %" for c, f in chosen.items())
                                  or "(none)") + "."]
    lines += ["", f"Evaluation took {results.get('seconds', 0)} s.", ""]
    return "\n".join(lines)


def _svd_markdown(svd: dict, n_splits: int) -> list[str]:
    """The SVD method's result in numbers: spectrum, kept rank, scores."""
    lines = ["## The SVD subspace method, in numbers", "",
             f"Set ft6+xyz, {n_splits} splits. Per category: the share of the characteristic "
             "energy in the first singular directions, the directions kept (the fewest holding "
             "95 % of the energy, the same number for every category), and the mean score "
             "Psi / N of its test trials for their own category and for the best other one.", "",
             "| category | energy share, first 4 directions | kept | own | best other |",
             "|---|---|---|---|---|"]
    for c, d in svd.items():
        shares = ", ".join(f"{100 * v:.1f}" for v in d["energy_share"][:4])
        lo, hi = d["rank"]
        label = f"{int(c):+d} deg" if int(c) else "0 deg"
        lines.append(f"| {label} | {shares} % | {lo if lo == hi else f'{lo}-{hi}'} "
                     f"| {d['score_own']:.3f} | {d['score_best_other']:.3f} |")
    return lines + ["", "Where the own score is not above the best other one, the kept "
                    "subspaces do not separate the categories.", ""]


def _estimate_note(tables: dict) -> list[str]:
    """What the estimate's row beside the tables means, and where it is true
    by construction."""
    if evaluation.ESTIMATE not in tables:
        return []
    return ["The estimate's verdict (beside the tables) fits the misalignment estimate's roll "
            "model on each split's training trials against their labels (S1's hand at the "
            "pre-grasp pose relative to the pole the set-up knows: `smc/reflex/labels.py`) "
            "and reads a test trial's estimate as the nearest category. Its `all` row reads "
            "S1's wrist orientation, which knows the commanded roll because the pole here "
            "stands upright: true by construction, not a result (the supervisor's estimate "
            "leaves S1's orientation out).", ""]


def _k_range(k: dict) -> str:
    return f"{k['min']}" if k["min"] == k["max"] else f"{k['min']}-{k['max']} (median {k['median']:g})"


BEST_OF_PAPER = {s: max(row[s] for row in evaluation.PAPER.values() if s in row)
                 for s in ("ft6", "ft6+z", "ft6+xyz")}
"""The estimate's row is held against the best of the paper's five per set."""


def _curves_note(p: dict) -> str:
    """Why Figures 6 and 7 may not read as the tables do."""
    n, of = min(p["curve_splits"], p["n_splits"]), p["n_splits"]
    if n >= of:
        return f"Figures 6 and 7 average over the tables' {of} splits.\n"
    return (f"Figures 6 and 7 average over the first {n} of the tables' {of} splits "
            f"(`curve_splits`: every point of a curve refits every method, so the curves "
            f"take {n}); at zero noise and at the full exemplar count they read a few points "
            f"off Table 2's mean over all {of}, by which splits they drew.\n")


def _free_air_markdown(results: dict) -> list[str]:
    """What the tables owe to what the robot knows before contact."""
    rows = results.get("free_air")
    pc = results.get("pre_contact")
    if not rows:
        return []
    lines = ["### Before any contact: what the tables owe to gravity on the hand", "",
             "The same methods, splits and protocol on the **servo** episode's wrist F/T alone "
             "(`ft6`): the hand in free air, before it touches the pole. Where the operator "
             "rolls his wrist by the category at an upright pole (the paper's set-up), the "
             "hand's weight turns with the wrist and the F/T reads the category before any "
             "contact.", "",
             "| method | servo episode, ft6: mean correct | 95 % interval |", "|---|---|---|"]
    for method, row in rows.items():
        c = row["ft6"]
        lines.append(f"| {figures.method_title(method)} | {100 * c['mean']:.2f} % | "
                     f"{100 * c['ci95'][0]:.1f}-{100 * c['ci95'][1]:.1f} % |")
    if pc:
        def r2(group, axis):
            v = pc[group][axis]
            return "n/a" if v is None else f"{v:.2f}"

        lines += ["", f"Out-of-fold R^2 of the misalignment label (roll / pitch) from S1 and "
                  f"the F/T over the servo's last third and the approach up to the first force "
                  f"change ({pc['n']} trials, `smc/reflex/pre_contact.py`): S1 "
                  f"{r2('S1', 'roll')} / {r2('S1', 'pitch')}, F/T {r2('S3', 'roll')} / "
                  f"{r2('S3', 'pitch')}, both {r2('S1+S3', 'roll')} / {r2('S1+S3', 'pitch')}. "
                  "Near 1: a rule on what the robot knows before contact (its kinematics, the "
                  "weight on its wrist) reads the category; the leaning pole "
                  "(`isac-smc lean-world`) is where it cannot."]
    return lines + [""]


def tables_markdown(tables: dict, signal_sets) -> str:
    """Tables 2-6: a table per method, a row per signal set, against the paper."""
    lines = []
    for method, row in tables.items():
        lines.append(f"### {figures.method_title(method)}\n")
        lines.append("| signal set | ours: mean correct | 95 % interval | splits | paper "
                     "| the paper's figure |")
        lines.append("|---|---|---|---|---|---|")
        for s in signal_sets:
            cell = row[s]
            paper = evaluation.PAPER.get(method, BEST_OF_PAPER).get(s)
            paper_text = f"{100 * paper:.2f} %" if paper is not None else "-"
            verdict = "-" if paper is None else "met" if cell["mean"] >= paper else "**not met**"
            mark = " *" if cell.get("interval") == WILSON_ONE_SPLIT else ""
            lines.append(f"| {s} | {100 * cell['mean']:.2f} % | {100 * cell['ci95'][0]:.1f}-"
                         f"{100 * cell['ci95'][1]:.1f} %{mark} | {cell['n_splits']} | "
                         f"{paper_text} | {verdict} |")
        lines.append("")
    return "\n".join(lines)


def below_paper(tables: dict) -> list[str]:
    """Cells where our mean is below the paper's figure."""
    out = []
    for method, row in tables.items():
        for s, paper in evaluation.PAPER.get(method, BEST_OF_PAPER).items():
            if s in row and row[s]["mean"] < paper:
                out.append(f"{figures.method_title(method)}, {s}: {100 * row[s]['mean']:.1f} % "
                           f"< paper {100 * paper:.1f} %")
    return out
