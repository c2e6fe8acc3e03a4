"""The subcommands that hand a dataset to other tools: export it as a
LeRobot dataset."""

from __future__ import annotations

from pathlib import Path

from isac_drake.apps import options as opt
from isac_drake.apps.options import EXIT_OK, PROG

FORMATS = ("lerobot",)


def add_export(sub) -> None:
    p = sub.add_parser(
        "export", help="export a dataset for other tools: a LeRobot dataset",
        description="Write a dataset folder's trials as a LeRobotDataset (LeRobot's format "
                    "v3.0, docs/lerobot.md) into a new folder: one episode per trial, sorted by "
                    "trial id, one frame per bus sample at the bus's rate; the bus channels as "
                    "observation.state, the joints as observation.joint_positions, the motor "
                    "commands as action, the motor state, next.done and next.success (the "
                    "grasp's outcome, on the last frame); each episode's trial in "
                    "meta/isac_trials.json. With --video, the head camera's colour video as "
                    "observation.images.head, rendered by simulating each (teleoperated) trial "
                    "again. Needs pyarrow, and PyAV for --video (pip install "
                    "'isac_drake[export]'); not LeRobot.")
    p.add_argument("data", metavar="DATASET", help="dataset folder (isac-smc teleop --out)")
    p.add_argument("--format", default="lerobot", choices=FORMATS,
                   help="what to write (default: %(default)s)")
    p.add_argument("--out", "-o", required=True, metavar="DIR",
                   help="the folder to write; it must not exist yet")
    p.add_argument("--video", action="store_true",
                   help="add the head camera's video (observation.images.head, mp4): each "
                        "trial simulated again from its scenario and seed and its camera "
                        "rendered at every bus sample (~25 s a trial); a trial that does not "
                        "simulate again as recorded is refused. Teleoperated trials only")
    p.add_argument("--skip-invalid", action="store_true",
                   help="go on without the unreadable or invalid trial files (named on "
                        "stderr) instead of refusing the dataset")
    p.set_defaults(func=run_export)


def run_export(args) -> int:
    import sys

    from isac_drake.data.dataset import load_dataset
    from isac_drake.data.errors import InvalidTrialsError
    from isac_drake.data.lerobot_export import export_lerobot, video_codec

    out = Path(args.out)
    if out.exists() or out.is_symlink():  # before loading a dataset for nothing
        raise opt.UsageError(f"--out {out} already exists; the export writes a new folder "
                             "(remove it, or give another --out)")
    opt.output_folder(out, "--out")
    if args.video:
        video_codec()  # PyAV installed, with an encoder: before loading and simulating
    dataset = load_dataset(args.data, on_error="skip")
    if dataset.problems and not args.skip_invalid:
        raise InvalidTrialsError(dataset.folder, dataset.problems,
                                 advice="fix or delete them, or pass --skip-invalid to export "
                                        "the others")
    for problem in dataset.problems:
        print(f"{PROG}: skipped {opt.one_line(problem)}", file=sys.stderr)
    video = None
    if args.video:
        video = _video_source(dataset)
    done = export_lerobot(dataset, out, video=video)
    videos = (f", {done.video_files} {done.video_codec} video file(s)" if args.video else "")
    print(f"LeRobot dataset (v3.0) of {done.episodes} episodes, {done.frames} frames at "
          f"{done.fps} fps written to {done.out} ({done.data_files} data file(s){videos})")
    print(f"task: {done.task!r}; each episode's trial: {done.out / 'meta' / 'isac_trials.json'}")
    print(f"load it offline: LeRobotDataset('isac/{done.out.name}', root={str(done.out)!r})")
    return EXIT_OK


def _video_source(trials):
    """export_lerobot's `video`: each trial's head-camera frames, simulated
    again (apps.trial_video), its progress on stderr (a trial takes tens of
    seconds). Refuses an autonomous trial before simulating any."""
    import sys
    import time

    from isac_drake.data.lerobot_export import ExportError

    autonomous = [t.trial_id for t in trials if t.autonomous]
    if autonomous:
        raise ExportError(f"--video simulates teleoperated trials only, and trial "
                          f"{autonomous[0]} is autonomous (its SMC model is not in the file); "
                          "export without --video")
    from isac_drake.apps.trial_video import head_camera_frames

    total, seen = len(trials), []

    def frames(trial):
        seen.append(trial.trial_id)
        start = time.perf_counter()
        yield from head_camera_frames(trial)
        print(f"{PROG}: video {len(seen)}/{total}: {trial.trial_id} simulated again and "
              f"rendered in {time.perf_counter() - start:.1f} s", file=sys.stderr)

    return frames
