"""The figures of the SMC evaluation: the characteristic signals, Figures 6
and 7, the confusions (matplotlib, Agg).

Each `*_figure` function builds a Figure (the tests read its artists), each
`plot_*` function builds one and saves it as a PNG (figure_style: fonts of
at least 9 pt, 100 dpi).
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import Normalize
from matplotlib.ticker import MaxNLocator

from isac_drake.smc.evaluation import PAPER_TABLE
from isac_drake.studies.figure_style import save, styled, text_colour

METHOD_NAMES = {"lag0": "cross-correlation, lag 0", "maxlag": "cross-correlation, max over lags",
                "corr_less_auto": "correlation less autocorrelation", "svd": "SVD subspace",
                "mlp": "multilayer perceptron",
                "estimate": "the estimate's verdict (nearest category to the misalignment "
                            "estimate)"}
# Curves that may coincide (equal accuracy) stay visible: a large hollow
# marker around a smaller one, and different dashes.
_NOISE_MODES = (
    ("characteristic", "noise added to the characteristic signals (the paper's Fig. 6)",
     dict(color="C0", ls="-", marker="o", ms=9, mfc="none", mew=1.5)),
    ("observed", "noise added to the observed signals",
     dict(color="C3", ls="--", marker="s", ms=4)))
_EXEMPLAR_STYLES = {"best": dict(ls="-", marker="o", ms=11, mfc="none", mew=1.5),
                    "random": dict(ls="--", marker="s", ms=7, mfc="none", mew=1.5),
                    "worst": dict(ls=":", marker="^", ms=4)}


def method_title(method: str) -> str:
    """E.g. "Table 2: cross-correlation, lag 0" (the paper's table of the
    method; "Beside the tables: ..." for ours)."""
    if method not in PAPER_TABLE:
        return f"Beside the tables: {METHOD_NAMES[method]}"
    return f"Table {PAPER_TABLE[method]}: {METHOD_NAMES[method]}"


def _panel_legend(fig, axes, n_used: int, **kw):
    """The one legend of a grid of panels (from its first panel): in the last
    empty slot if the grid has one, else right of the panels (a figure
    legend at the top would sit on the suptitle)."""
    from matplotlib.lines import Line2D

    handles, labels = axes.flat[0].get_legend_handles_labels()
    # solid, whatever the first panel dashed (a line lying on another's)
    handles = [Line2D([], [], color=h.get_color()) if isinstance(h, Line2D) else h
               for h in handles]
    if n_used < axes.size:
        axes.flat[-1].legend(handles, labels, loc="center", **kw)
    else:
        fig.legend(handles, labels, loc="outside right upper", **kw)


def constant_channels(chars: dict, channel_names) -> list[str]:
    """Channels whose characteristic signal is zero in every category: they
    were constant throughout the episode in every trial (energy normalization
    leaves nothing of a constant)."""
    return [name for j, name in enumerate(channel_names)
            if not any(np.any(chi[j]) for chi in chars.values())]


def characteristic_figure(chars: dict, channel_names, *, units, salient, episode: str):
    """Characteristic signals of one episode: a panel per channel that
    changed (title: name, raw unit, salient ones in bold), a line per
    category (dashed where it lies on another's); the channels that never
    changed are named in a note."""
    constant = constant_channels(chars, channel_names)
    shown = [j for j, name in enumerate(channel_names) if name not in constant]
    cols = 4
    rows = max(1, int(np.ceil(len(shown) / cols)))
    with styled():
        fig, axes = plt.subplots(rows, cols, figsize=(3.1 * cols, 2.0 * rows + 1.3),
                                 squeeze=False, sharex=True, sharey=True, layout="constrained")
        for k, j in enumerate(shown):
            ax = axes.flat[k]
            drawn = []
            for category, chi in sorted(chars.items()):
                # A category whose line lies on one already drawn (e.g. two that
                # stay at 0) is dashed over it, so both colours show.
                same = sum(np.allclose(chi[j], d, atol=0.01) for d in drawn)
                ax.plot(np.linspace(0, 1, chi.shape[1]), chi[j], label=f"{category:+d} deg",
                        **({"ls": (3 * same, (3, 3)), "lw": 2.0} if same else {}))
                drawn.append(chi[j])
            bold = channel_names[j] in salient
            ax.set_title(f"{channel_names[j]} [{units[j]}]" + (", salient" if bold else ""),
                         fontweight="bold" if bold else "normal")
            ax.grid(alpha=0.3)
            # the panel below is empty: this one carries the time axis
            below = k + cols
            if below >= len(shown) and below < rows * cols:
                ax.xaxis.set_tick_params(labelbottom=True)
        for ax in axes.flat[len(shown):]:
            ax.axis("off")
        title = (f"Characteristic signals, episode '{episode}' ("
                 + ("bold: salient" if salient else "no channel salient") + "; raw unit in [ ])")
        if constant:
            note = "Not shown, constant in every trial of the episode: " + ", ".join(
                f"{n} [{units[list(channel_names).index(n)]}]" for n in constant)
            title += "\n" + textwrap.fill(note, width=int(28 * cols))
        fig.suptitle(title)
        fig.supxlabel("time in the episode, normalized (0: start, 1: end)")
        fig.supylabel("energy-normalized signal (no unit)")
        if shown:
            _panel_legend(fig, axes, len(shown), title="initial wrist roll")
        fig.draw_without_rendering()
    return fig


def plot_characteristic(chars: dict, channel_names, *, units, salient, episode: str, path: Path):
    save(characteristic_figure(chars, channel_names, units=units, salient=salient,
                               episode=episode), path)


def _splits_note(splits: int | None, of: int | None) -> str:
    if splits is None:
        return ""
    part = f"the first {splits} of the tables' {of} splits" if of and of != splits else \
        f"{splits} splits"
    return f"\nmean over {part}"


def noise_figure(noise: dict, *, chance: float | None = None, splits: int | None = None,
                 of: int | None = None):
    """Accuracy against noise energy: a panel per method, noise added to the
    characteristic signals and to the observed ones; `chance`: the fraction
    correct of a guess, drawn as a line; splits (of the tables' `of`): what
    the curves average over, in the title."""
    methods = list(noise)
    cols = 3
    rows = int(np.ceil(len(methods) / cols))
    with styled():
        fig, axes = plt.subplots(rows, cols, figsize=(3.4 * cols, 2.5 * rows + 1.2),
                                 sharex=True, sharey=True, squeeze=False, layout="constrained")
        for ax, method in zip(axes.flat, methods):
            for mode, label, style in _NOISE_MODES:
                pts = np.array(noise[method][mode])
                ax.plot(100 * pts[:, 0], 100 * pts[:, 1], label=textwrap.fill(label, 28),
                        clip_on=False, **style)
            if chance is not None:
                ax.axhline(100 * chance, color="0.4", lw=1, ls=":",
                           label=f"chance ({100 * chance:.0f} %)")
            ax.set_title(method_title(method).replace(": ", "\n"))
            ax.set_ylim(0, 105)
            ax.grid(alpha=0.3)
        for k, ax in enumerate(axes.flat):
            if k >= len(methods):
                ax.axis("off")
            elif k + cols >= len(methods):
                ax.xaxis.set_tick_params(labelbottom=True)
        fig.supxlabel("noise energy [% of the signal energy]")
        fig.supylabel("correct [%]")
        fig.suptitle("Figure 6: accuracy against noise (signal set ft6+xyz)"
                     + _splits_note(splits, of))
        _panel_legend(fig, axes, len(methods))
        fig.draw_without_rendering()
    return fig


def plot_noise(noise: dict, path: Path, *, chance: float | None = None,
               splits: int | None = None, of: int | None = None):
    save(noise_figure(noise, chance=chance, splits=splits, of=of), path)


def exemplars_figure(exemplars: dict, *, splits: int | None = None, of: int | None = None):
    """Accuracy against the number of exemplars: best, random, worst choice;
    splits (of the tables' `of`): what the curves average over."""
    with styled():
        fig, ax = plt.subplots(figsize=(6.4, 4.4), layout="constrained")
        for curve, pts in exemplars.items():
            pts = np.array(pts)
            ax.plot(pts[:, 0], 100 * pts[:, 1], label=f"{curve} choice", clip_on=False,
                    **_EXEMPLAR_STYLES.get(curve, {}))
        ax.set_xlabel("exemplars per category for the characteristic signals")
        ax.set_ylabel("correct [%] (lag-0 correlation)")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_ylim(0, 105)
        ax.grid(alpha=0.3)
        ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=len(exemplars),
                  frameon=False)
        fig.suptitle("Figure 7: number of exemplars" + _splits_note(splits, of))
        fig.draw_without_rendering()
    return fig


def plot_exemplars(exemplars: dict, path: Path, *, splits: int | None = None,
                   of: int | None = None):
    save(exemplars_figure(exemplars, splits=splits, of=of), path)


def confusion_figure(tables: dict, classes, *, signal_set: str):
    """A confusion matrix per method, on one colour scale (0 to the test
    cases per true roll); each count in black or white by its cell."""
    methods = list(tables)
    matrices = [np.array(tables[m][signal_set]["confusion"]) for m in methods]
    per_row = max(int(m.sum(axis=1).max()) for m in matrices) if matrices else 1
    cmap, norm = plt.get_cmap("Blues"), Normalize(0, max(per_row, 1))
    ticks = [f"{c:+d}" for c in classes]
    with styled():
        fig, axes = plt.subplots(1, len(methods), figsize=(2.7 * len(methods), 3.7),
                                 squeeze=False, layout="constrained")
        for ax, method, m in zip(axes[0], methods, matrices):
            ax.imshow(m, cmap=cmap, norm=norm)
            for i in range(m.shape[0]):
                for j in range(m.shape[1]):
                    ax.text(j, i, str(m[i, j]), ha="center", va="center", fontsize=10,
                            color=text_colour(cmap(norm(m[i, j]))))
            ax.set_xticks(range(len(classes)), ticks)
            ax.set_yticks(range(len(classes)), ticks)
            # wrapped to the panel's width: a long name ran into its neighbour's
            ax.set_title("\n".join(textwrap.fill(part, width=26)
                                   for part in method_title(method).split(": ")),
                         fontsize=9)
        fig.supxlabel("estimated roll [deg]")
        fig.supylabel("true roll [deg]")
        fig.suptitle(f"Confusion matrices, signal set '{signal_set}', all splits "
                     f"({per_row} test cases per true roll)")
        fig.draw_without_rendering()
    return fig


def plot_confusions(tables: dict, classes, *, signal_set: str, path: Path):
    save(confusion_figure(tables, classes, signal_set=signal_set), path)
