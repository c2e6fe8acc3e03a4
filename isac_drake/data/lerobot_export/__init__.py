"""Trials as a LeRobotDataset: LeRobot's on-disk format, codebase version
v3.0, written with pyarrow alone (LeRobot itself is not needed to write it,
only to read it). numpy + pyarrow (no pydrake, no lerobot).

One episode per trial, in the order of the trial ids; one frame per bus
sample, at the bus's rate. What `LeRobotDataset(repo_id, root=DIR)` reads:

    DIR/meta/info.json                         codebase_version, fps, features, totals
    DIR/meta/stats.json                        per feature: min max mean std count q01..q99
    DIR/meta/tasks.parquet                     the task strings (a pandas frame indexed by task)
    DIR/meta/episodes/chunk-000/file-000.parquet   one row per episode: its frames'
                                               range, its data file, its stats/<feature>/<stat>
    DIR/data/chunk-CCC/file-FFF.parquet        the frames, whole episodes per file
    DIR/meta/isac_trials.json                  each episode's trial (LeRobot ignores it)
    DIR/videos/observation.images.head/chunk-CCC/file-FFF.mp4
                                               with `video`: the head camera, whole
                                               episodes per file (PyAV; see below)

The layout follows LeRobot's own writer (lerobot/datasets/lerobot_dataset.py
and utils.py of lerobot 0.4.4: DEFAULT_DATA_PATH, DEFAULT_EPISODES_PATH,
create_empty_dataset_info; compute_stats.py for the stats' keys).

Per frame (the bus sample at time t of a trial):

    observation.state            float32 (19,)  the bus channels, names = channel names
    observation.joint_positions  float32 (9,)   the latest joint sample at or before t
    action                       float32 (7,)   the latest command at or before t (x y z
                                                roll pitch yaw fingers: held between commands)
    motor_state                  int64          the motor state at t, an index into
                                                MOTOR_STATE_NAMES (info.json's names)
    next.done                    bool           True on the episode's last frame only
    next.success                 bool           the physics' outcome on the last frame,
                                                False on every other
    timestamp                    float32        frame_index / fps: time since the trial's
                                                first bus sample
    frame_index, episode_index, index, task_index   int64

observation.images.head (with `video` only): the head camera's colour image
at the frame's bus time, (H, W, 3) uint8, as LeRobot's videos: info.json's
feature has dtype "video" and its stream's info, the frames are encoded
with PyAV at the dataset's fps (LeRobot's codec, libsvtav1 with its
settings, where this PyAV has it; else libx264, else mpeg4), yuv420p; the
episodes table says each episode's video file and its span in it
(videos/<key>/from_timestamp, to_timestamp). Its stats are per colour
channel in [0, 1], shape (3, 1, 1), as LeRobot's; exact, from the pixels'
histograms. Where the frames come from is the caller's: `video(trial)`
gives a trial's frames (the sim layer renders them; this module has no
pydrake).

next.success: LeRobot's simulated datasets (PushT) set it on every frame
after which the task counts as done. A trial's grasp is judged once, by the
pull test at its end, so only the last frame can say it held.

    common   the layout's paths and LeRobot's defaults, ExportError, LeRobotExport
    frames   a trial's frames and the features' table
    stats    the features' statistics and their arrow columns
    video    the head camera's video (PyAV)
    writer   export_lerobot: the tables and files, written atomically
"""

from isac_drake.data.lerobot_export.common import (
    CODEBASE_VERSION, MOTOR_STATE_NAMES, QUANTILES, VIDEO_KEY, ExportError, LeRobotExport)
from isac_drake.data.lerobot_export.frames import episode_frames, frame_rate, latest_at_or_before
from isac_drake.data.lerobot_export.stats import feature_stats
from isac_drake.data.lerobot_export.video import video_codec
from isac_drake.data.lerobot_export.writer import export_lerobot, task_text

__all__ = ["CODEBASE_VERSION", "MOTOR_STATE_NAMES", "QUANTILES", "VIDEO_KEY", "ExportError",
           "LeRobotExport",
           "episode_frames", "export_lerobot", "feature_stats", "frame_rate",
           "latest_at_or_before", "task_text", "video_codec"]
