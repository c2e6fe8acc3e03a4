"""The pole from one depth image: back-project, segment the tall vertical
cylinder, fit its axis and radius. Pure numpy/scipy (no Drake), so it can be
tested on synthetic images and reused on recorded ones.

Segmentation relies on what the pole is, not on what else is in view (the
arm, the torso's edge): a vertical cylinder stacks its points over one
small patch of the floor plan at every height. The patch of the plan
covered at the most distinct heights is the pole's; the points over it are
fitted with a circle in (x, y), robustly, and outliers (the hand next to
the pole) trimmed.

A pole that leans (sim/objects/pole.py) stacks its points over a patch that slides
with height. Where no vertical column is found, or the one found slopes,
the points are sheared,
x - sx (z - z0) and y - sy (z - z0), over a grid of slopes (dx/dz, dy/dz),
and the shear whose column covers the most heights is fitted as above: the
fit is then the axis where it crosses z0 (the grasp height). Every fit
also reports the axis's slope, from a line through its slices' centres
(the camera's lean fit); a vertical pole is fitted as an upright column,
without the shear.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage, optimize

CELL_M = 0.02  # plan grid for segmentation: a pole (r 2 cm) covers 2-3 cells
SLICE_M = 0.02  # height bins
WINDOW_M = 0.045  # points this close to the candidate axis are fitted
MIN_HEIGHT_M = 0.2  # a pole shows at least this much of its height
MIN_POINTS = 40
RADIUS_RANGE_M = (0.005, 0.08)  # fits outside are not a pole
MAX_RMS_M = 0.015
SURFACE_BAND_M = 0.004  # at least this close to the first axis's surface
# The shears tried where no vertical column is found: slopes dx/dz, dy/dz in
# steps the 3 x 3-cell window tolerates (+/-3 cm over half a metre of pole),
# to beyond sim/objects/pole.LEAN_LIMIT_DEG (tan 20 deg = 0.36).
SHEAR_STEP = 0.06
MAX_SHEAR = 0.42
SEARCH_EVERY = 3  # the shear search scores every 3rd point (the fit uses all)
REFINE = 2  # fits of a leaning pole: at the grid's shear, then at the slope that fit found
# A vertical column whose slices' centres slope by less than this is the
# pole upright (fitted without shear); more (1.7 deg), it is fitted leaning.
VERTICAL_SLOPE = 0.03


@dataclass(frozen=True)
class Intrinsics:
    """A pinhole camera: pixel (u, v) = column, row; (cx, cy) the principal
    point in the same units (pixel centres at integer coordinates, as in
    Drake's CameraInfo)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float


@dataclass(frozen=True)
class PoleFit:
    """A cylinder: axis at (x, y) [m, world] (where it crosses the height
    asked for, for a pole found leaning), radius [m], from n_points points
    with rms_m the rms distance to its surface; slope (dx/dz, dy/dz) of its
    axis, fitted through its height slices' centres (0, 0: vertical).
    turn_deg: the object's turn about its axis, where its finder fits one
    (tube_finder; 0 for a cylinder)."""

    x: float
    y: float
    radius: float
    n_points: int
    rms_m: float
    slope: tuple[float, float] = (0.0, 0.0)
    turn_deg: float = 0.0


def back_project(depth: np.ndarray, intrinsics: Intrinsics, X_WC: np.ndarray) -> np.ndarray:
    """World points (N, 3) of the valid pixels (finite, > 0) of a depth
    image (depth along the camera's +z, metres); X_WC a 4x4 pose."""
    depth = np.asarray(depth, float).reshape(intrinsics.height, intrinsics.width)
    v, u = np.nonzero(np.isfinite(depth) & (depth > 0))
    z = depth[v, u]
    K = intrinsics
    p_C = np.stack([(u - K.cx) * z / K.fx, (v - K.cy) * z / K.fy, z])
    X = np.asarray(X_WC, float)
    return (X[:3, :3] @ p_C).T + X[:3, 3]


def find_pole(depth: np.ndarray, intrinsics: Intrinsics, X_WC: np.ndarray, *,
              radius_prior: float | None = None, height: float | None = None,
              slope_guess=None) -> PoleFit | None:
    """The pole seen in one depth image, or None. With `radius_prior` (the
    known pole's radius) the axis is fitted with the radius held at it: a
    free fit to a half-visible circle trades radius for depth, and depth
    noise biases it (measured: radius 1-2 mm short, the axis as much too
    near the camera, at 0.6-0.9 m). The reported radius is the free fit's.
    With `height`, a pole that no vertical column finds is searched for
    leaning (the module docstring) and its axis reported at that height;
    `slope_guess` (an earlier frame's slope) is tried before the search."""
    points = back_project(depth, intrinsics, X_WC)
    fit = _fit_column(points, radius_prior=radius_prior)
    if height is None or (fit is not None and max(map(abs, fit.slope)) < VERTICAL_SLOPE):
        return fit
    if fit is not None:
        shear = fit.slope
    elif slope_guess is not None and max(map(abs, slope_guess)) >= VERTICAL_SLOPE and (
            _fit_column(sheared(points, slope_guess, height), radius_prior=radius_prior)):
        shear = tuple(float(v) for v in slope_guess)
    else:
        shear = best_shear(points, height)
    for _ in range(REFINE):  # the grid's shear, then the fitted slope, sheared again
        if shear is None:
            return None
        fit = _fit_column(sheared(points, shear, height), radius_prior=radius_prior)
        if fit is None:
            return None
        shear = (shear[0] + fit.slope[0], shear[1] + fit.slope[1])
    return PoleFit(fit.x, fit.y, fit.radius, fit.n_points, fit.rms_m, shear)


def sheared(points: np.ndarray, shear, z0: float) -> np.ndarray:
    """points with x, y shifted by -shear (z - z0): a pole of that slope stands upright."""
    out = points.copy()
    out[:, :2] -= np.outer(points[:, 2] - z0, shear)
    return out


def best_shear(points: np.ndarray, z0: float) -> tuple[float, float] | None:
    """The slope (dx/dz, dy/dz) whose sheared points stack the tallest column,
    one axis at a time (dy/dz, dx/dz at it, dy/dz again: a lean along one
    smears the column along the other; ties: the smaller slope), then on
    finer grids around the best (ties: the best so far), or None without
    points."""
    sample = points[::SEARCH_EVERY]
    slopes = sorted(np.arange(-MAX_SHEAR, MAX_SHEAR + 1e-9, SHEAR_STEP), key=abs)
    if len(sample) == 0:
        return None

    def tallest(shears) -> tuple[float, float]:
        heights = [_column_height(sheared(sample, s, z0)) for s in shears]
        return shears[int(np.argmax(heights))]  # ties: the first, the smaller slope

    _, sy = tallest([(0.0, s) for s in slopes])
    sx, _ = tallest([(s, sy) for s in slopes])
    best = tallest([(sx, s) for s in slopes])
    for h in (SHEAR_STEP / 2, SHEAR_STEP / 4):  # then finer, around the best (first)
        best = tallest([(best[0] + i * h, best[1] + j * h) for i, j in _AROUND])
    return tuple(float(v) for v in best)


_AROUND = [(0, 0)] + [(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1) if (i, j) != (0, 0)]


def _column_height(points: np.ndarray) -> float:
    """How many distinct height slices the best 3 x 3-cell column of the plan covers."""
    if len(points) == 0:
        return 0.0
    ij = np.floor(points[:, :2] / CELL_M).astype(np.int64)
    k = np.floor(points[:, 2] / SLICE_M).astype(np.int64)
    ij -= ij.min(axis=0)
    k -= k.min()
    nx, ny = ij.max(axis=0) + 1
    cell = ij[:, 0] * ny + ij[:, 1]
    distinct = np.unique(cell * (k.max() + 1) + k) // (k.max() + 1)  # one per (cell, slice)
    heights = np.bincount(distinct, minlength=nx * ny).reshape(nx, ny).astype(float)
    return float(np.max(ndimage.uniform_filter(heights, size=3, mode="constant")) * 9)


def _fit_column(points: np.ndarray, *, radius_prior: float | None) -> PoleFit | None:
    """The vertical pole among `points` (the steps of find_pole), or None."""
    candidate = segment_pole(points)
    if candidate is None:
        return None
    axis, r0 = slice_axis(candidate, radius=radius_prior)
    if axis is None:
        return None
    # Only points near that cylinder's surface: the hand beside the pole
    # shares its column at a few heights but not its surface.
    resid = np.hypot(*(candidate[:, :2] - axis).T) - r0
    candidate = candidate[np.abs(resid) < max(3.0 * _mad(resid), SURFACE_BAND_M)]
    if len(candidate) < MIN_POINTS:
        return None
    inliers, free = _robust_fit(candidate[:, :2], guess=axis)
    if inliers is None or not RADIUS_RANGE_M[0] <= free[2] <= RADIUS_RANGE_M[1]:
        return None
    xy = candidate[inliers, :2]
    if np.ptp(candidate[inliers, 2]) < MIN_HEIGHT_M or len(xy) < MIN_POINTS:
        return None
    centre = free[:2]
    if radius_prior is not None:
        centre, _ = fit_circle(xy, radius=radius_prior, guess=free[:2])
    rms = float(np.sqrt(np.mean((np.hypot(*(xy - centre).T) - free[2]) ** 2)))
    if rms > MAX_RMS_M:
        return None
    slope = axis_slope(candidate[inliers], radius=radius_prior or free[2])
    return PoleFit(float(centre[0]), float(centre[1]), float(free[2]), len(xy), rms, slope)


def axis_slope(points: np.ndarray, *, radius: float) -> tuple[float, float]:
    """(dx/dz, dy/dz) of a line through the centres of `points`' height
    slices, each a circle of `radius`, weighted by its points: the axis's
    tilt in the frame the points are given in."""
    k = np.floor(points[:, 2] / SLICE_M).astype(int)
    _, labels, counts = np.unique(k, return_inverse=True, return_counts=True)
    used = counts >= 8
    if used.sum() < 3:
        return (0.0, 0.0)
    keep = used[labels]
    labels = (np.cumsum(used) - 1)[labels[keep]]
    n = int(used.sum())
    centres = circle_centres(points[keep, :2], labels, n, radius=float(radius))
    z = np.bincount(labels, weights=points[keep, 2], minlength=n) / counts[used]
    w = counts[used].astype(float)
    zc = z - np.average(z, weights=w)
    denom = np.sum(w * zc * zc)
    if denom <= 0:
        return (0.0, 0.0)
    slope = (w * zc) @ (centres - np.average(centres, axis=0, weights=w)) / denom
    return float(slope[0]), float(slope[1])


def slice_axis(points: np.ndarray, *, radius: float | None) -> tuple[np.ndarray | None, float]:
    """A robust first axis: a circle fitted in every height slice (at
    `radius`, or free), then the median over slices, so that slices where
    something else stands beside the pole are outvoted. (axis, radius)."""
    k = np.floor(points[:, 2] / SLICE_M).astype(int)
    _, labels, counts = np.unique(k, return_inverse=True, return_counts=True)
    used = counts >= 8
    if used.sum() * SLICE_M < MIN_HEIGHT_M / 2:
        return None, 0.0
    keep = used[labels]
    # renumber the slices with enough points 0..n-1
    labels = (np.cumsum(used) - 1)[labels[keep]]
    xy = points[keep, :2]
    if radius is None:
        centres, radii = kasa_fits(xy, labels, int(used.sum()))
        return np.median(centres, axis=0), float(np.median(radii))
    centres = circle_centres(xy, labels, int(used.sum()), radius=radius)
    return np.median(centres, axis=0), float(radius)


def kasa_fits(xy: np.ndarray, labels: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """kasa_fit of each group of points (labels 0..n-1) at once, by its
    normal equations: (centres (n, 2), radii (n,))."""
    x, y = xy[:, 0], xy[:, 1]
    b = -(x * x + y * y)

    def total(w):
        return np.bincount(labels, weights=w, minlength=n)

    one = np.bincount(labels, minlength=n).astype(float)
    sx, sy, sxx, sxy, syy = total(x), total(y), total(x * x), total(x * y), total(y * y)
    A = np.stack([np.stack([sxx, sxy, sx], -1), np.stack([sxy, syy, sy], -1),
                  np.stack([sx, sy, one], -1)], 1)
    rhs = np.stack([total(x * b), total(y * b), total(b)], -1)
    D, E, F = np.linalg.solve(A, rhs[..., None])[..., 0].T
    c = np.stack([-D / 2, -E / 2], -1)
    return c, np.sqrt(np.maximum((c * c).sum(axis=1) - F, 0.0))


def circle_centres(xy: np.ndarray, labels: np.ndarray, n: int, *, radius: float,
                   iterations: int = 30, tol_m: float = 1e-12) -> np.ndarray:
    """The centre of each group's circle of `radius` (labels 0..n-1) in
    geometric least squares, all groups at once: Gauss-Newton from their
    algebraic fits, a step halved where it would raise a group's cost.
    (One scipy least_squares call per height slice was most of the cost
    of a frame's fit: 6 % of a teleoperated trial, bench_accounting.py.)"""
    c, _ = kasa_fits(xy, labels, n)

    def total(w):
        return np.bincount(labels, weights=w, minlength=n)

    def residuals(c):
        d = xy - c[labels]
        rho = np.hypot(d[:, 0], d[:, 1])
        return d, rho, total((rho - radius) ** 2)

    d, rho, cost = residuals(c)
    for _ in range(iterations):
        r = rho - radius
        ux, uy = d[:, 0] / rho, d[:, 1] / rho  # the residual's gradient is -(ux, uy)
        a, b, e = total(ux * ux), total(ux * uy), total(uy * uy)
        gx, gy = total(ux * r), total(uy * r)
        det = a * e - b * b
        det = np.where(np.abs(det) > 1e-300, det, np.inf)
        step = np.stack([(e * gx - b * gy) / det, (a * gy - b * gx) / det], -1)
        for _ in range(8):  # halve where the cost rises
            trial = c + step
            d_t, rho_t, cost_t = residuals(trial)
            worse = cost_t > cost * (1 + 1e-12) + 1e-30
            if not worse.any():
                break
            step[worse] *= 0.5
        c, d, rho, cost = trial, d_t, rho_t, cost_t
        if np.max(np.abs(step)) < tol_m:
            break
    return c


def segment_pole(points: np.ndarray) -> np.ndarray | None:
    """The points (M, 3) near the most vertical column of `points`, or None."""
    if len(points) < MIN_POINTS:
        return None
    ij = np.floor(points[:, :2] / CELL_M).astype(int)
    k = np.floor(points[:, 2] / SLICE_M).astype(int)
    lo = ij.min(axis=0)
    ij -= lo
    shape = tuple(ij.max(axis=0) + 1)
    # Distinct heights per cell, then over 3 x 3 cells (a pole straddles cells).
    cells = np.unique(np.column_stack([ij, k]), axis=0)
    heights = np.zeros(shape)
    np.add.at(heights, (cells[:, 0], cells[:, 1]), 1.0)
    score = ndimage.uniform_filter(heights, size=3, mode="constant") * 9
    best = np.unravel_index(np.argmax(score), shape)
    if score[best] * SLICE_M < MIN_HEIGHT_M:
        return None
    near = np.all(np.abs(ij - best) <= 1, axis=1)
    # The axis guess: median over heights of each height's median, so an
    # object beside the pole at a few heights does not pull it.
    per_slice = [np.median(points[near & (k == s), :2], axis=0) for s in np.unique(k[near])]
    guess = np.median(per_slice, axis=0)
    close = np.hypot(*(points[:, :2] - guess).T) < WINDOW_M
    return points[close] if close.sum() >= MIN_POINTS else None


def fit_circle(xy: np.ndarray, *, radius: float | None = None, guess=None,
               loss: str = "linear", f_scale: float = 1.0) -> tuple[np.ndarray, float]:
    """Geometric least-squares circle through xy (N, 2): (centre, radius),
    started from `guess` or the algebraic (Kasa) fit. With `radius` given,
    only the centre is fitted."""
    if guess is None:
        c, r0 = kasa_fit(xy)
    else:
        c = np.asarray(guess, float)
        r0 = float(np.mean(np.hypot(*(xy - c).T)))
    if radius is None:
        res = optimize.least_squares(lambda p: np.hypot(*(xy - p[:2]).T) - p[2],
                                     [*c, r0], loss=loss, f_scale=f_scale)
        return res.x[:2], float(res.x[2])
    res = optimize.least_squares(lambda p: np.hypot(*(xy - p).T) - radius, c,
                                 loss=loss, f_scale=f_scale)
    return res.x, float(radius)


def kasa_fit(xy: np.ndarray) -> tuple[np.ndarray, float]:
    """Algebraic circle fit: x^2 + y^2 + D x + E y + F = 0 in least squares."""
    A = np.column_stack([xy, np.ones(len(xy))])
    b = -(xy ** 2).sum(axis=1)
    (D, E, F), *_ = np.linalg.lstsq(A, b, rcond=None)
    c = np.array([-D / 2, -E / 2])
    return c, float(np.sqrt(max(c @ c - F, 0.0)))


def _mad(resid: np.ndarray) -> float:
    """A robust standard deviation (scaled median absolute deviation)."""
    return float(1.4826 * np.median(np.abs(resid - np.median(resid))))


def _robust_fit(xy: np.ndarray, *, guess):
    """Free soft-L1 fit from `guess`, then trims points beyond 3 robust
    sigmas (at least 3 mm) and refits in plain least squares, twice.
    (inlier mask, [x, y, r])."""
    centre, r = fit_circle(xy, guess=guess, loss="soft_l1", f_scale=0.005)
    keep = np.ones(len(xy), bool)
    for _ in range(2):
        resid = np.hypot(*(xy - centre).T) - r
        keep = np.abs(resid) < max(3.0 * _mad(resid), 0.003)
        if keep.sum() < MIN_POINTS:
            return None, None
        centre, r = fit_circle(xy[keep], guess=centre)
    return keep, np.array([*centre, r])

