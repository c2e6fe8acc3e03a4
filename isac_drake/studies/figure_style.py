"""What every figure shares so that it reads at 100 % zoom: font sizes (at
least 9 pt at the saved size), the saved resolution, annotation colours that
contrast with their background, and labels moved apart where they would
overlap. Matplotlib only (Agg)."""

from __future__ import annotations

from collections.abc import Sequence
from contextlib import contextmanager
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DPI = 100
MIN_FONT_PT = 9
STYLE = {
    "font.size": 10, "axes.titlesize": 10, "axes.labelsize": 10, "xtick.labelsize": 9,
    "ytick.labelsize": 9, "legend.fontsize": 9, "legend.title_fontsize": 9,
    "figure.titlesize": 11, "figure.labelsize": 10, "savefig.dpi": DPI, "figure.dpi": DPI,
}


@contextmanager
def styled():
    """Figures built (and saved) inside use STYLE. Tick labels are made when
    a figure is first drawn, so builders end with `fig.draw_without_rendering()`
    inside this context."""
    with plt.rc_context(STYLE):
        yield


def save(fig, path: Path) -> None:
    with styled():
        fig.savefig(path, dpi=DPI)
    plt.close(fig)


def text_colour(rgba) -> str:
    """"black" or "white", whichever contrasts more with a background of
    colour `rgba` (WCAG relative luminance: both contrast equally at 0.179)."""
    r, g, b = (c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in rgba[:3])
    return "white" if 0.2126 * r + 0.7152 * g + 0.0722 * b < 0.179 else "black"


def stagger(fig, labels: Sequence, *, step_pt: float = 12.0, gap_px: float = 4.0) -> list[int]:
    """Moves each annotation in `labels` (left to right, all offset in points
    from one baseline) one row further from the axes (up for a positive
    offset, down for a negative one) while it would overlap a label already
    in that row. Returns each label's row."""
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()
    rows: list[list] = []
    placed = []
    for label in labels:
        box = label.get_window_extent(renderer)
        row = 0
        while row < len(rows) and any(box.x0 < b.x1 + gap_px and b.x0 < box.x1 + gap_px
                                      for b in rows[row]):
            row += 1
        if row == len(rows):
            rows.append([])
        rows[row].append(box)
        dx, dy = label.xyann
        label.xyann = (dx, dy + (step_pt if dy >= 0 else -step_pt) * row)
        placed.append(row)
    return placed
