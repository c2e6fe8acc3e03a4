"""The robot's own body filtered out of the head camera's depth image
(sim/vision/self_filter.py): its pixels dropped, what stands in front of it
and away from it kept."""

import numpy as np

from isac_drake.sim.vision.self_filter import DILATE_PX, MARGIN_M, self_filtered


def _images():
    """A wall at 1.2 m; the robot's arm at 0.5 m over columns 20-29; in the
    camera's image a pole at 0.4 m (in front of the arm) over rows 0-4."""
    robot = np.full((20, 60), np.inf, dtype=np.float32)
    robot[:, 20:30] = 0.5
    seen = np.full((20, 60), 1.2, dtype=np.float32)
    seen[:, 20:30] = 0.5 + 0.5 * MARGIN_M  # the arm, seen with noise under the margin
    seen[:5, 22:26] = 0.4  # something in front of the arm
    return seen, robot


def test_the_robots_pixels_and_their_fattened_edge_are_dropped():
    seen, robot = _images()
    out = self_filtered(seen, robot)
    assert np.isnan(out[5:, 20:30]).all()  # the arm
    edge = slice(20 - DILATE_PX, 30 + DILATE_PX)
    assert np.isnan(out[5:, edge]).all()  # its edge, where a stereo camera fattens it
    assert np.isfinite(out[:, :20 - DILATE_PX]).all() and np.isfinite(out[:, 30 + DILATE_PX:]).all()
    np.testing.assert_array_equal(out[:, 40:], seen[:, 40:])  # the rest unchanged


def test_what_stands_in_front_of_the_arm_is_kept():
    seen, robot = _images()
    out = self_filtered(seen, robot)
    np.testing.assert_array_equal(out[:5, 22:26], seen[:5, 22:26])


def test_without_the_robot_in_view_nothing_is_dropped():
    seen, _ = _images()
    nothing = np.full(seen.shape, np.inf, dtype=np.float32)
    np.testing.assert_array_equal(self_filtered(seen, nothing), seen)
    assert self_filtered(seen, nothing) is not seen  # a new array
