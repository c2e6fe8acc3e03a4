"""The open-world study's figures: a map of the pole region with the
teaching grid and the held-out positions coloured by grasp success."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle

from isac_drake.studies.figure_style import save, styled

RUN_TITLES = {"reflex": "with the reflex", "no_reflex": "without the reflex"}


def open_world_map_figure(open_world: dict):
    """One panel per autonomous run, a top view as ISAC sees it (forward, +x,
    up the page; its left, +y, to the left): the region (grey), the teaching
    positions (black x), every held-out position as a disc coloured by the
    share of its rolls whose grasp held; a pole the camera did not find at
    some roll is ringed by a red square."""
    runs = open_world["autonomous"]
    (cx, cy), (sx, sy) = open_world["region"]["center"], open_world["region"]["size"]
    teach = np.array(open_world["teaching_positions"], dtype=float).reshape(-1, 2)
    with styled():
        fig, axes = plt.subplots(len(runs), 1, figsize=(7.5, 2.9 * len(runs) + 1.2),
                                 sharex=True, layout="constrained", squeeze=False)
        scatter = None
        for ax, (name, run) in zip(axes[:, 0], runs.items()):
            ax.add_patch(Rectangle((cy - sy / 2, cx - sx / 2), sy, sx, color="0.92", zorder=0,
                                   label="pole region"))
            ax.plot(teach[:, 1], teach[:, 0], "kx", ms=8, mew=1.5, label="teaching position")
            pts = run["per_position"]
            xy = np.array([p["position"] for p in pts], dtype=float).reshape(-1, 2)
            share = np.array([np.mean(p["success"]) for p in pts], dtype=float)
            scatter = ax.scatter(xy[:, 1], xy[:, 0], c=share, cmap="RdYlGn", vmin=0, vmax=1,
                                 s=70, edgecolors="0.2", linewidths=0.6, zorder=3,
                                 label="held-out position")
            lost = np.array([p["position"] for p in pts if not all(p["pole_found"])],
                            dtype=float).reshape(-1, 2)
            if len(lost):
                ax.plot(lost[:, 1], lost[:, 0], "s", mfc="none", mec="C3", ms=13, mew=1.5,
                        label="pole not found (a roll)")
            s = run["success"]
            rate = "-" if s["rate"] is None else f"{100 * s['rate']:.0f} %"
            ax.set_title(f"{RUN_TITLES.get(name, name)}: {rate} held "
                         f"({s['successes']}/{s['n']})")
            ax.set_ylabel("pole x [m]\n(ISAC faces up)")
            ax.set_aspect("equal")
            ax.set_xlim(cy + sy / 2 + 0.03, cy - sy / 2 - 0.03)  # ISAC's left on the left
            ax.set_ylim(cx - sx / 2 - 0.03, cx + sx / 2 + 0.03)
            ax.grid(alpha=0.3)
        axes[-1, 0].set_xlabel("pole y [m] (ISAC's left to the left)")
        axes[-1, 0].legend(loc="upper center", bbox_to_anchor=(0.5, -0.35), ncol=4,
                           frameon=False)
        if scatter is not None:
            fig.colorbar(scatter, ax=axes[:, 0].tolist(), shrink=0.8,
                         label="share of the position's\nrolls held")
        fig.suptitle("Autonomous grasps at held-out pole positions")
        fig.draw_without_rendering()
    return fig


def plot_open_world_map(open_world: dict, path: Path):
    save(open_world_map_figure(open_world), path)
