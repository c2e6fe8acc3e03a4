"""The robot's own body taken out of a depth image: a self-filter.

A robot that looks at what it reaches for sees its own arm in front of it.
Robots of this kind filter their own body out of their depth data by
rendering their own model at the joint angles their encoders read, padded
by a margin, and dropping the pixels that model explains (the PR2's
robot_self_filter in ROS; MoveIt's depth-image mesh filter). Here the render
scene renders the robot without the object (render_scene.HeadDepthCamera,
its robot_depth_image), and a pixel is the robot's where the camera sees
no nearer than the robot's own surface (minus MARGIN_M) or beside it
(DILATE_PX): what stands in front of the arm is kept.

Why it is needed: a tube or pole near the robot's side of the region stands
behind the arm at home, and the column the finders look for is then the
arm's sloped link (measured: 5 of 200 tubes not found, 3 fitted leaning the
wrong way, in the tube world's camera arm before it).

Pure numpy/scipy (no Drake).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

MARGIN_M = 0.03  # the stereo noise at 0.6 m (about 3 mm), a 1 % depth scale, the links' padding
DILATE_PX = 5  # the stereo camera's edge fattening (2 px) and its calibration's rotation (< 0.5 deg)


def self_filtered(depth: np.ndarray, robot_depth: np.ndarray) -> np.ndarray:
    """`depth` (the camera's, noisy) with the robot's own pixels NaN:
    where `robot_depth` (the robot alone, rendered at its joint angles) has
    a surface and the camera sees nothing nearer than it by MARGIN_M, grown
    by DILATE_PX. A new array; depth's other pixels unchanged."""
    depth = np.asarray(depth, dtype=np.float32)
    robot = np.asarray(robot_depth, dtype=np.float32).reshape(depth.shape)
    has_robot = np.isfinite(robot) & (robot > 0)
    seen = np.where(np.isfinite(depth) & (depth > 0), depth, np.inf)
    in_front = has_robot & (seen < robot - MARGIN_M)
    own = ndimage.binary_dilation(has_robot & ~in_front, iterations=DILATE_PX)
    # A pixel nearer than the robot's surface there stays even beside it.
    return np.where(own & ~in_front, np.float32(np.nan), depth)
