"""Figures and the Markdown report of an SMC evaluation (matplotlib, Agg)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from isac_drake.smc.evaluation import PAPER, PAPER_TABLE  # noqa: E402

METHOD_NAMES = {"lag0": "cross-correlation, lag 0", "maxlag": "cross-correlation, max over lags",
                "corr_less_auto": "correlation less autocorrelation", "svd": "SVD subspace",
                "mlp": "multilayer perceptron"}


def plot_characteristic(chars: dict, channel_names, *, units, salient, episode: str, path: Path):
    """Characteristic signals of one episode: one panel per channel, one line
    per category; salient channels' titles in bold."""
    n = len(channel_names)
    cols = 4
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.2 * rows), squeeze=False)
    for j, name in enumerate(channel_names):
        ax = axes[j // cols][j % cols]
        for category, chi in sorted(chars.items()):
            t = np.linspace(0, 1, chi.shape[1])
            ax.plot(t, chi[j], label=f"{category:+d} deg")
        ax.set_title(name + (" (salient)" if name in salient else ""), fontsize=9,
                     fontweight="bold" if name in salient else "normal")
        ax.set_xlabel("normalized time in episode [-]", fontsize=7)
        ax.set_ylabel(f"energy-normalized [{units[j]}/norm]", fontsize=7)
        ax.tick_params(labelsize=7)
    for j in range(n, rows * cols):
        axes[j // cols][j % cols].axis("off")
    axes[0][0].legend(fontsize=7)
    fig.suptitle(f"Characteristic signals, episode '{episode}' (bold: salient)")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def plot_noise(noise: dict, path: Path):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, mode, title in zip(axes, ("characteristic", "observed"),
                               ("noise added to the characteristic signals (paper's Fig. 6)",
                                "noise added to the observed signals")):
        for method, curves in noise.items():
            pts = np.array(curves[mode])
            ax.plot(100 * pts[:, 0], 100 * pts[:, 1], marker="o", label=METHOD_NAMES[method])
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("noise energy [% of signal energy]")
        ax.set_ylim(0, 105)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("correct [%]")
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def plot_exemplars(exemplars: dict, path: Path):
    fig, ax = plt.subplots(figsize=(6, 4))
    for curve, pts in exemplars.items():
        pts = np.array(pts)
        ax.plot(pts[:, 0], 100 * pts[:, 1], marker="o", label=curve)
    ax.set_xlabel("exemplars per category for the characteristic signals [-]")
    ax.set_ylabel("correct [%] (lag-0 correlation)")
    ax.set_ylim(0, 105)
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("Number of exemplars (paper's Fig. 7)")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def plot_confusions(tables: dict, classes, *, signal_set: str, path: Path):
    methods = list(tables)
    fig, axes = plt.subplots(1, len(methods), figsize=(3.2 * len(methods), 3.2))
    for ax, method in zip(np.atleast_1d(axes), methods):
        m = np.array(tables[method][signal_set]["confusion"])
        ax.imshow(m, cmap="Blues")
        for i in range(m.shape[0]):
            for j in range(m.shape[1]):
                ax.text(j, i, str(m[i, j]), ha="center", va="center", fontsize=8)
        ticks = [f"{c:+d}" for c in classes]
        ax.set_xticks(range(len(classes)), ticks)
        ax.set_yticks(range(len(classes)), ticks)
        ax.set_xlabel("estimated roll [deg]")
        ax.set_ylabel("true roll [deg]")
        ax.set_title(METHOD_NAMES[method], fontsize=8)
    fig.suptitle(f"Confusion matrices, signal set '{signal_set}' (all splits)")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def tables_markdown(tables: dict, signal_sets) -> str:
    lines = []
    for method, row in tables.items():
        lines.append(f"### Table {PAPER_TABLE[method]}: {METHOD_NAMES[method]}\n")
        lines.append("| signal set | ours: mean correct | 95 % interval | splits | paper |")
        lines.append("|---|---|---|---|---|")
        for s in signal_sets:
            cell = row[s]
            paper = PAPER[method].get(s)
            paper_text = f"{100 * paper:.2f} %" if paper is not None else "-"
            lines.append(f"| {s} | {100 * cell['mean']:.2f} % | {100 * cell['ci95'][0]:.1f}-"
                         f"{100 * cell['ci95'][1]:.1f} % | {cell['n_splits']} | {paper_text} |")
        lines.append("")
    return "\n".join(lines)


def below_paper(tables: dict) -> list[str]:
    """Cells where our mean is below the paper's figure."""
    out = []
    for method, row in tables.items():
        for s, paper in PAPER[method].items():
            if s in row and row[s]["mean"] < paper:
                out.append(f"{method} / {s}: {100 * row[s]['mean']:.1f} % < paper {100 * paper:.1f} %")
    return out


def plot_success_by_roll(runs: dict, rolls, *, unseen, path: Path):
    """Grouped bars: grasp success per initial roll, one bar per run
    ({label: autonomous summary}); unseen rolls shaded."""
    fig, ax = plt.subplots(figsize=(9, 4.6))
    width = 0.8 / max(len(runs), 1)
    x = np.arange(len(rolls))
    for k, (label, summary) in enumerate(runs.items()):
        rates = [100 * (summary["by_roll"].get(str(r)) or {}).get("success_rate", np.nan)
                 for r in rolls]
        ax.bar(x + (k - (len(runs) - 1) / 2) * width, rates, width, label=label)
    for i, r in enumerate(rolls):
        if r in unseen:
            ax.axvspan(i - 0.45, i + 0.45, color="0.9", zorder=-1)
    ax.set_xticks(x, [f"{r:+d}°" for r in rolls])
    ax.set_xlabel("initial wrist roll (shaded: never seen in teleoperation)")
    ax.set_ylabel("grasp held [%]")
    ax.set_ylim(0, 105)
    ax.legend(fontsize=8, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=len(runs),
              frameon=False)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def plot_roll_estimates(pairs, categories, path: Path):
    """The supervisor's first roll estimate against the trial's initial roll."""
    fig, ax = plt.subplots(figsize=(5, 4.5))
    pts = np.array(pairs, dtype=float).reshape(-1, 2)
    jitter = np.random.default_rng(0).uniform(-0.4, 0.4, len(pts))
    ax.scatter(pts[:, 0] + jitter, pts[:, 1], s=12, alpha=0.6)
    lim = max(20.0, np.abs(pts).max() + 2) if len(pts) else 20.0
    ax.plot([-lim, lim], [-lim, lim], color="0.5", lw=1, label="estimate = roll")
    for c in categories:
        ax.axhline(c, color="0.85", lw=0.8, zorder=-1)
    ax.set_xlabel("initial wrist roll [deg] (jittered)")
    ax.set_ylabel("estimated roll [deg]")
    ax.set_title("roll interpolated between characteristic signals", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
