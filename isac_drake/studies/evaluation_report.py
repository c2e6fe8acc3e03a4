"""The paper's evaluation on a dataset: Tables 2-6, Figures 6-7, the
characteristic signals and confusion matrices, into DIR/results.json,
DIR/report.md and PNG figures."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from isac_drake.smc import evaluation
from isac_drake.smc.features import prepare
from isac_drake.smc.model import DEFAULT_EPISODE, SmcModel, learn, standardize
from isac_drake.smc.signal_sets import signal_set
from isac_drake.studies import figures

SIGNAL_SETS = ("ft6", "ft6+z", "ft6+xyz", "salient", "all")
PRE_GRASP = ("approach", "stop")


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
    data = prepare(trials, episode, K_p=model.lengths[episode], smooth=model.smoothed)
    names = list(data.channel_names)
    X = standardize(data.X)
    y = data.y
    sets = {s: signal_set(s, names, salient=model.salient[episode]) for s in SIGNAL_SETS}
    splits = evaluation.random_splits(y, config.n_train, config.n_test, n_splits=config.n_splits,
                                      seed=config.seed)
    progress(f"Tables 2-6: {len(splits)} splits x {len(sets)} signal sets x 5 methods")
    tables = evaluation.accuracy_table(X, y, names, signal_sets=sets, splits=splits,
                                       n_jobs=config.n_jobs)
    curve_splits = splits[:config.curve_splits]
    paper_set = [names.index(c) for c in sets["ft6+xyz"]]
    progress("Figure 6: noise curves")
    noise = evaluation.noise_curves(X[:, paper_set], y, curve_splits,
                                    fractions=config.noise_fractions, seed=config.seed)
    progress("Figure 7: exemplar curves")
    exemplars = evaluation.exemplar_curves(X[:, paper_set], y, curve_splits, seed=config.seed)

    results = {
        "format": "isac_drake.smc_evaluation", "format_version": 1,
        "episode": episode, "n_trials": len(trials),
        "protocol": {"n_train_per_category": config.n_train, "n_test_per_category": config.n_test,
                     "n_splits": config.n_splits, "curve_splits": config.curve_splits,
                     "seed": config.seed, "K_p": model.lengths[episode]},
        "signal_sets": sets,
        "salient": {s: list(v) for s, v in model.salient.items()},
        "tables": {m: {s: c.as_dict() for s, c in row.items()} for m, row in tables.items()},
        "paper": evaluation.PAPER,
        "noise": noise, "exemplars": exemplars,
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
    figures.plot_noise(results["noise"], out / "noise.png", chance=1 / len(model.categories))
    figures.plot_exemplars(results["exemplars"], out / "exemplars.png")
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
        f"category, over {p['n_splits']} random splits; mean accuracy and 95 % t-interval. "
        f"K_p = {p['K_p']} samples.", "",
        "Signal sets: " + "; ".join(f"`{s}` = {', '.join(c)}"
                                    for s, c in results["signal_sets"].items()),
        "(the paper's 9-dimension set is F/T plus position; its text names Y and Z, which makes "
        "8: we add X, Y and Z).", "",
        tables_markdown(results["tables"], list(results["signal_sets"])),
        "## Against the paper", "",
    ]
    if below:
        lines += ["The paper's figure is **not met** in:", ""] + [f"- {b}" for b in below] + [""]
    else:
        lines += ["The paper's figure is **met** by every method on every signal set.", ""]
    if any(b.startswith(figures.method_title("svd")) for b in below):
        lines += [
            "The SVD subspace method asks only whether each observed channel lies in the span of "
            "a category's characteristic signals; it ignores which channel should match which, "
            "and a span does not change when a vector changes sign. The +10 and -10 deg "
            "categories differ mostly by the sign of their signals (torque_x above all: the "
            "pole rests on mirror-image post pairs), so their subspaces nearly coincide, and with "
            f"centred, energy-normalized signals in R^{p['K_p']} the 0 deg span overlaps them too: "
            "the projection energy hardly separates the categories (the paper too found it the "
            "weakest method). We report it as it is; the simulation was not tuned to the answer.",
            ""]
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
        "signals (squares); a panel per method, signal set ft6+xyz.", "",
        "![exemplars](exemplars.png)", "",
        "Figure 7: accuracy of the lag-0 correlation against the number of exemplars per "
        "category used for the characteristic signals: best, random and worst choices.", "",
        "![confusion](confusion.png)", "",
        "Confusion matrices of the ft6+xyz set, summed over the splits (rows: true roll).", "",
        "## Salient signals per episode", "",
    ]
    for state, names in results["salient"].items():
        lines.append(f"- {state}: {', '.join(names) if names else '(none)'}")
    lines += ["", f"Evaluation took {results.get('seconds', 0)} s.", ""]
    return "\n".join(lines)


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
            paper = evaluation.PAPER[method].get(s)
            paper_text = f"{100 * paper:.2f} %" if paper is not None else "-"
            verdict = "-" if paper is None else "met" if cell["mean"] >= paper else "**not met**"
            lines.append(f"| {s} | {100 * cell['mean']:.2f} % | {100 * cell['ci95'][0]:.1f}-"
                         f"{100 * cell['ci95'][1]:.1f} % | {cell['n_splits']} | {paper_text} "
                         f"| {verdict} |")
        lines.append("")
    return "\n".join(lines)


def below_paper(tables: dict) -> list[str]:
    """Cells where our mean is below the paper's figure."""
    out = []
    for method, row in tables.items():
        for s, paper in evaluation.PAPER[method].items():
            if s in row and row[s]["mean"] < paper:
                out.append(f"{figures.method_title(method)}, {s}: {100 * row[s]['mean']:.1f} % "
                           f"< paper {100 * paper:.1f} %")
    return out
