"""The ground-truth table of a trial, and the data layer's independence
from Drake (judge_grasp's verdicts are tested in test_simulation.py)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np

from isac_drake.data.grasp import TRUTH_FIELDS, truth_log


class _Rotation:
    def __init__(self, R):
        self._R = R

    def matrix(self):
        return self._R


class _Pose:
    def __init__(self, R, p):
        self._R, self._p = _Rotation(R), p

    def rotation(self):
        return self._R

    def translation(self):
        return self._p


class _Kinematics:
    """Hand at (q0, 0, 1), yawed by q1 about z: any object with X_WH(q) will do."""

    def X_WH(self, q):
        c, s = np.cos(q[1]), np.sin(q[1])
        R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        return _Pose(R, np.array([q[0], 0.0, 1.0]))


def test_truth_log_pose_rotated_force_and_pads():
    times = np.array([0.0, 0.1, 0.2])
    arm_q = np.array([[0.3, 0.0], [0.4, np.pi / 2], [0.5, np.pi / 2]])
    pads = np.array([[1.0, 2.0, 3.0]] * 3)
    ft_times = np.array([0.05, 0.15])  # before the first: the first sample is held back
    ft_forces = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    truth = truth_log(times, arm_q, pads, ft_times=ft_times, ft_forces=ft_forces,
                      kinematics=_Kinematics())
    col = {n: i for i, n in enumerate(TRUTH_FIELDS)}
    assert truth.shape == (3, len(TRUTH_FIELDS))
    np.testing.assert_allclose(truth[:, col["hand_x"]], [0.3, 0.4, 0.5])
    np.testing.assert_allclose(truth[:, [col["axis_x"], col["axis_y"]]], [[1, 0], [0, 1], [0, 1]],
                               atol=1e-12)
    wrist = truth[:, [col["wrist_fx"], col["wrist_fy"], col["wrist_fz"]]]
    # samples 0, 0, 1 of the F/T, rotated into the world by the hand's yaw
    np.testing.assert_allclose(wrist, [[1, 0, 0], [0, 1, 0], [-2, 0, 0]], atol=1e-12)
    np.testing.assert_array_equal(truth[:, col["pad_finger_1"]:], pads)


def test_data_layer_does_not_import_pydrake():
    """Datasets load on a machine without Drake."""
    code = ("import sys, isac_drake.data.atomic, isac_drake.data.dataset, isac_drake.data.errors, "
            "isac_drake.data.grasp, isac_drake.data.motor, isac_drake.data.trial, "
            "isac_drake.data.trial_file, isac_drake.data.validation; "
            "print(sorted({m.split('.')[0] for m in sys.modules}"
            " & {'pydrake', 'scipy', 'sklearn'}), "
            "[m for m in sys.modules if m.startswith('isac_drake.') and "
            "not m.startswith(('isac_drake.data', 'isac_drake.errors', 'isac_drake.api'))])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[] []"
