"""A square tube from one depth image: its axis, its lean and its turn about
its own axis. Pure numpy/scipy (no Drake), as the pole finder is.

The pole finder (pole_finder.find_pole) first finds the tube as it finds a
pole: the column of points that stacks over one patch of the floor plan,
sheared when it leans, fitted with a circle. That gives the column and its
slope (find_tube says how near). The points near it are then fitted with
the tube's own surface: a prism
whose section is a square with rounded corners, of the known side and
corner radius. The fit moves the axis (x, y at the grasp height), tilts it
(the lean's roll and pitch) and turns the square about it; each point's
residual is its distance to the surface (a signed distance, robust to the
hand's points beside it by a soft-L1 loss). A square seen from one side
shows one face or two: either fixes the turn, modulo its 90 degrees.

The turn is fitted from three starts, 30 degrees apart, and the best kept:
the distance to a square has a local minimum at every eighth of a turn.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage, optimize

from isac_drake.sim.vision.pole_finder import (
    PoleFit, back_project, best_shear, find_pole, segment_pole, sheared)

MARGIN_M = 0.012  # points this far beyond the circumscribed radius are not the tube's
EDGE_PX = 3  # the stereo camera's edge fattening (2 px) and a pixel more
EDGE_JUMP_M = 0.03  # a jump in depth this large is an edge, not a surface's slope
GUESS_M = 0.03  # how far the free circle's centre may lie from the tube's (module docstring)
LOSS_SCALE_M = 0.002  # the soft-L1 loss's scale: about the stereo noise at 0.7 m
TURN_STARTS_DEG = (-30.0, 0.0, 30.0)
MIN_POINTS = 40
MAX_RMS_M = 0.006


@dataclass(frozen=True)
class TubeSection:
    """What the finder knows of the tube: its side and outer corner radius
    [m], and the conventions of its kind: rotation(roll, pitch, turn) [deg]
    -> R_WT (3, 3), the tube's axis its z; lean_from_slope(slope) -> the
    lean [roll, pitch] of an axis slope (dx/dz, dy/dz)."""

    side: float
    corner: float
    rotation: object
    lean_from_slope: object


def rounded_square_distance(q: np.ndarray, *, side: float, corner: float) -> np.ndarray:
    """Signed distance [m] of section points q (N, 2) to a square of `side`
    with corners rounded by `corner`, centred at 0 (negative inside)."""
    d = np.abs(q) - (side / 2 - corner)
    outside = np.hypot(np.maximum(d[:, 0], 0.0), np.maximum(d[:, 1], 0.0))
    return outside + np.minimum(np.maximum(d[:, 0], d[:, 1]), 0.0) - corner


def find_tube(depth: np.ndarray, intrinsics, X_WC: np.ndarray, *, section: TubeSection,
              height: float, slope_guess=None) -> PoleFit | None:
    """The tube in one depth image, or None: a PoleFit whose axis crosses
    `height` at (x, y), its slope that of the fitted lean and its turn_deg
    the fitted turn (within +/-45 deg); radius: half the side.

    The pole finder's free circle (no radius prior) finds the column: a
    circle held at half the side does not fit the flat face a square shows,
    and the free one fits it with a larger radius, its centre up to 3 cm
    off. So the section's first fit starts at the column's visible points
    pushed back from the camera by half the side, and takes the points
    within GUESS_M of them; the second takes those near the first fit's.
    Where no circle fits (a flat face seen square on fits one metres wide),
    the guess is the tallest column's centre (column_guess)."""
    guess = find_pole(depth, intrinsics, X_WC, height=height, slope_guess=slope_guess)
    if guess is None:
        guess = column_guess(back_project(depth, intrinsics, X_WC), height=height,
                             slope_guess=slope_guess, radius=section.side / 2)
    if guess is None:
        return None
    points = back_project(without_edges(depth), intrinsics, X_WC)
    camera_xy = np.asarray(X_WC)[:2, 3]
    fit = guess
    for window in (GUESS_M, 0.0):
        near = _near(points, fit, section=section, height=height, extra=window)
        if len(near) < MIN_POINTS:
            return None
        if fit is guess:
            fit = _pushed_back(near, guess, camera_xy, section=section, height=height)
        fit = fit_section(near, fit, section=section, height=height)
        if fit is None:
            return None
    return fit


def column_guess(points: np.ndarray, *, height: float, slope_guess, radius: float
                 ) -> PoleFit | None:
    """The tallest column of `points` (N, 3) as a guess of the tube's axis,
    with no circle fitted: the shear that stacks it (an earlier frame's
    slope, else the pole finder's search) and the median of its points at
    that shear, or None without a column."""
    shear = (tuple(float(v) for v in slope_guess) if slope_guess is not None
             else best_shear(points, height))
    if shear is None:
        return None
    column = segment_pole(sheared(points, shear, height))
    if column is None:
        return None
    x, y = np.median(column[:, :2], axis=0)
    return PoleFit(float(x), float(y), radius, len(column), 0.0, shear)


def without_edges(depth: np.ndarray) -> np.ndarray:
    """The depth image with the pixels within EDGE_PX of a depth edge (a jump
    of EDGE_JUMP_M or more between valid pixels) removed (NaN): where a
    stereo camera fattens the nearer surface and puts its flying pixels
    (depth_noise.py), the surface's own shape is not seen. Holes (no depth)
    are no edge: the camera's dropout is scattered."""
    d = np.where(np.isfinite(depth) & (depth > 0), depth, np.nan).astype(float)
    size = 2 * EDGE_PX + 1
    jump = (ndimage.maximum_filter(np.where(np.isnan(d), -np.inf, d), size=size)
            - ndimage.minimum_filter(np.where(np.isnan(d), np.inf, d), size=size))
    return np.where(jump < EDGE_JUMP_M, d, np.nan)


def _near(points, fit: PoleFit, *, section: TubeSection, height: float,
          extra: float) -> np.ndarray:
    """The points within the tube's circumscribed radius (plus MARGIN_M and
    `extra`) of the fit's axis."""
    half = section.side / 2 - section.corner
    reach = np.hypot(half, half) + section.corner + MARGIN_M + extra
    off = points[:, :2] - np.array([fit.x, fit.y]) - np.outer(points[:, 2] - height, fit.slope)
    return points[np.hypot(off[:, 0], off[:, 1]) < reach]


def _pushed_back(near, guess: PoleFit, camera_xy, *, section: TubeSection,
                 height: float) -> PoleFit:
    """The guess's axis moved to the visible points' centre at the grasp
    height, half the side further from the camera."""
    seen = near[:, :2] - np.outer(near[:, 2] - height, guess.slope)
    centre = np.median(seen, axis=0)
    away = centre - camera_xy
    centre = centre + section.side / 2 * away / np.linalg.norm(away)
    return PoleFit(float(centre[0]), float(centre[1]), section.side / 2, len(near), 0.0,
                   guess.slope)


def fit_section(near: np.ndarray, guess: PoleFit, *, section: TubeSection,
                height: float) -> PoleFit | None:
    """The tube's surface fitted to the points `near` it (N, 3) from `guess`
    (module docstring), or None when too few points lie on it."""
    roll0, pitch0 = section.lean_from_slope(guess.slope)
    best = None
    for start in TURN_STARTS_DEG:
        x0 = np.array([guess.x, guess.y, roll0, pitch0, guess.turn_deg + start])
        result = optimize.least_squares(_residuals, x0, args=(near, section, height),
                                        loss="soft_l1", f_scale=LOSS_SCALE_M,
                                        x_scale=[0.005, 0.005, 2.0, 2.0, 10.0])
        if best is None or result.cost < best.cost:
            best = result
    x, y, roll, pitch, turn = best.x
    resid = _residuals(best.x, near, section, height)
    inliers = np.abs(resid) < 3 * LOSS_SCALE_M
    rms = float(np.sqrt(np.mean(resid[inliers] ** 2))) if inliers.any() else np.inf
    if inliers.sum() < MIN_POINTS or rms > MAX_RMS_M:
        return None
    axis = np.asarray(section.rotation(roll, pitch, turn))[:, 2]
    return PoleFit(float(x), float(y), section.side / 2, int(inliers.sum()), rms,
                   (float(axis[0] / axis[2]), float(axis[1] / axis[2])),
                   turn_deg=float((turn + 45.0) % 90.0 - 45.0))


def _residuals(params, points, section: TubeSection, height: float) -> np.ndarray:
    x, y, roll, pitch, turn = params
    R = np.asarray(section.rotation(roll, pitch, turn))
    q = (points - np.array([x, y, height])) @ R  # each point in the tube's frame
    return rounded_square_distance(q[:, :2], side=section.side, corner=section.corner)

