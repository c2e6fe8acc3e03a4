"""The camera's fit of a square tube (sim/vision/tube_finder.py): the
rounded square's distance, the section fitted to synthetic points from a
guess that is off, the stereo edges removed, and the whole pipeline on a
rendered image."""

import numpy as np
import pytest

from isac_drake.sim.objects.pole import lean_from_slope
from isac_drake.sim.objects.tube import section, tube_rotation
from isac_drake.sim.vision.pole_finder import PoleFit
from isac_drake.sim.vision.tube_finder import (
    TubeSection, column_guess, fit_section, rounded_square_distance, without_edges)

SIDE, _, CORNER = section("30x30x2")
SHAPE = TubeSection(side=SIDE, corner=CORNER, lean_from_slope=lean_from_slope,
                    rotation=lambda r, p, t: tube_rotation([r, p], t).matrix())


def test_the_distance_is_zero_on_the_surface_and_negative_inside():
    q = np.array([[SIDE / 2, 0.0], [0.0, -SIDE / 2], [0.0, 0.0], [SIDE, 0.0]])
    d = rounded_square_distance(q, side=SIDE, corner=CORNER)
    np.testing.assert_allclose(d, [0.0, 0.0, -SIDE / 2, SIDE / 2], atol=1e-12)
    # the corner is rounded: its tip lies the corner's radius from the arc's centre
    c = SIDE / 2 - CORNER
    tip = np.array([[c + CORNER / np.sqrt(2), c + CORNER / np.sqrt(2)]])
    assert rounded_square_distance(tip, side=SIDE, corner=CORNER)[0] == pytest.approx(0.0)


def surface_points(turn, lean, centre, *, n=600, seed=0) -> np.ndarray:
    """Points on the flat faces of a tube, the half towards the robot (-x),
    heights 0.7-1.2 m."""
    rng = np.random.default_rng(seed)
    face = rng.integers(0, 4, n)
    half, flat = SIDE / 2, SIDE / 2 - CORNER
    u = rng.uniform(-flat, flat, n)
    qx = np.select([face == 0, face == 2], [half, -half], u)
    qy = np.select([face == 1, face == 3], [half, -half], u)
    local = np.column_stack([qx, qy, rng.uniform(-0.3, 0.2, n)])
    offsets = local @ tube_rotation(lean, turn).matrix().T
    return (offsets + np.array([*centre, 1.0]))[offsets[:, 0] < 0]


@pytest.mark.parametrize("turn, lean", [(0.0, (0.0, 0.0)), (25.0, (10.0, 2.0)),
                                        (-40.0, (-15.0, -3.0)), (44.0, (0.0, 0.0))])
def test_the_section_fit_finds_the_turn_lean_and_axis_from_a_guess_that_is_off(turn, lean):
    centre = (0.43, -0.2)
    points = surface_points(turn, lean, centre)
    guess = PoleFit(centre[0] + 0.004, centre[1] - 0.003, SIDE / 2, len(points), 0.0,
                    (0.0, 0.0))
    fit = fit_section(points, guess, section=SHAPE, height=1.0)
    assert fit is not None
    err = (fit.turn_deg - turn + 45.0) % 90.0 - 45.0  # the square's symmetry
    assert abs(err) < 0.2
    assert lean_from_slope(fit.slope) == pytest.approx(lean, abs=0.2)
    assert np.hypot(fit.x - centre[0], fit.y - centre[1]) < 5e-4


def test_without_edges_drops_pixels_beside_a_jump_and_keeps_those_beside_a_hole():
    depth = np.full((40, 40), 0.7, dtype=np.float32)
    depth[:, 20:] = 1.5  # a depth edge at column 20
    depth[10, 5] = np.nan  # a hole far from it
    out = without_edges(depth)
    assert np.isnan(out[:, 17:23]).all() and np.isfinite(out[:, :16]).sum() == 40 * 16 - 1
    assert np.isfinite(out[9:12, 4:7]).sum() == 8  # the hole's neighbours stay


@pytest.mark.parametrize("turn, lean", [(0.0, (0.0, 0.0)), (20.0, (9.0, 0.0)),
                                        (-40.0, (-15.0, -3.0))])
def test_the_tallest_column_guesses_the_axis_without_a_circle(turn, lean):
    """column_guess: the sheared column's median, on the visible half's
    points (within half the side of the axis), its slope the search's (a
    guess: the section fit then refines it)."""
    centre = (0.43, -0.2)
    points = surface_points(turn, lean, centre, n=3000)
    guess = column_guess(points, height=1.0, slope_guess=None, radius=SIDE / 2)
    assert np.hypot(guess.x - centre[0], guess.y - centre[1]) < SIDE / 2
    assert lean_from_slope(guess.slope) == pytest.approx(lean, abs=3.0)  # a coarse search
    assert column_guess(points[:10], height=1.0, slope_guess=None, radius=SIDE / 2) is None


@pytest.mark.parametrize("circle", [True, False])
def test_the_camera_fits_a_turned_leaning_tube_it_renders(circle, monkeypatch):
    """The whole pipeline on the head camera's images, noise and calibration
    error off: the turn and the lean as rendered; as well where the pole
    finder's circle fits nothing (a face seen square on), from the column."""
    from isac_drake.sim.vision import tube_finder

    if not circle:
        monkeypatch.setattr(tube_finder, "find_pole", lambda *a, **k: None)
    import sys
    from dataclasses import replace
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
    from bench_localization import run_fixation

    from isac_drake.sim.configs import CameraPerception, Tube
    from isac_drake.sim.scenario import load_scenario

    base = load_scenario()
    base.perception = CameraPerception()
    base.camera.noise_scale = base.camera.calibration_scale = 0.0
    tube = Tube(position=[0.43, -0.2, 1.0], turn_deg=-30.0, lean_deg=[8.0, -2.0])
    estimate, _ = run_fixation(replace(base, object=tube), (0.43, -0.2), seed=3, truth=tube)
    assert estimate.found and estimate.turn == pytest.approx(-30.0, abs=0.3)
    assert (estimate.lean_roll, estimate.lean_pitch) == pytest.approx((8.0, -2.0), abs=0.3)
    assert np.hypot(estimate.x - 0.43, estimate.y + 0.2) < 1e-3
