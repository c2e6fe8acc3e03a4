"""The subcommands a person watches: the interactive console, plots of
recorded trials, replay in Meshcat, Meldis or a static HTML page."""

from __future__ import annotations

import contextlib
import logging
from pathlib import Path

from isac_drake.apps import options as opt
from isac_drake.apps.commands_smc import load_trials
from isac_drake.apps.options import EXIT_OK, UsageError
from isac_drake.data.trial import TEACHING_ROLLS


@contextlib.contextmanager
def _drake_warnings_only():
    """Drake's log (spdlog, routed to Python's logger "drake") at warnings
    and above, e.g. without Meshcat's "listening for connections" line."""
    logger = logging.getLogger("drake")
    level = logger.level
    logger.setLevel(logging.WARNING)
    try:
        yield
    finally:
        logger.setLevel(level)


def add_interactive(sub) -> None:
    p = sub.add_parser(
        "interactive", help="teleoperate ISAC yourself from the Meshcat page",
        parents=[opt.port_option(), opt.scenario_option("teleop_trial.yaml")],
        description="Start the station with Meshcat (localhost; the URL is printed). The page "
                    "is the console: W/S A/D R/F jog the hand in x/y/z, E/Q roll the wrist, "
                    "1-6 command servo, approach, stop, grasp, hold (the pull test) and release, "
                    "Space starts and stops recording a trial, Escape quits; a gamepad jogs "
                    "too. Each recorded trial is saved into the dataset folder, labelled with "
                    "--category; its outcome comes from the physics.")
    p.add_argument("--category", type=opt.roll, default=0, metavar="ROLL",
                   help="the wrist roll [deg] the servo button reaches with, and the label: "
                        f"any whole degree within +/-{opt.ROLL_LIMIT_DEG}, as teleop "
                        "--categories takes (the default teaching's "
                        f"{opt.degrees(TEACHING_ROLLS)} among them); default: %(default)s")
    p.add_argument("--out", "-o", default="isac_dataset", metavar="DIR",
                   help="dataset folder for the recorded trials (default: %(default)s)")
    p.set_defaults(func=run_interactive)


def run_interactive(args) -> int:
    from isac_drake.apps.interactive import run_session
    from isac_drake.sim.scenario import scenario_from_yaml

    out = opt.output_folder(args.out, "--out")
    scenario = scenario_from_yaml(opt.scenario_text(args.scenario, "teleop_trial.yaml"))
    meshcat = opt.start_meshcat(args.port)
    print(f"Meshcat console: {meshcat.web_url()}", flush=True)
    print("keys: W/S A/D R/F jog x/y/z, E/Q roll, 1 servo, 2 approach, 3 stop, 4 grasp, "
          "5 hold, 6 release, Space record, Escape quit; the read-outs and the buttons are "
          "under 'Open Controls' (top right of the page)", flush=True)
    saved = run_session(scenario, args.category, out, meshcat=meshcat,
                        say=lambda m: print(m, flush=True))
    print(f"{len(saved)} trial(s) saved in {out}")
    return EXIT_OK


def add_plot(sub) -> None:
    p = sub.add_parser("plot", help="plot a recorded trial or a dataset",
                       description="Plot every channel of a trial file grouped by sensor, with "
                                   "the motor-state episodes shaded and the events marked; for a "
                                   "dataset folder, the mean and spread per category over "
                                   "duration-normalized episodes.")
    p.add_argument("source", metavar="TRIAL_FILE|DATASET",
                   help="a trial .h5 file or a dataset folder")
    p.add_argument("--out", "-o", metavar="PNG",
                   help="image to write (default: next to the trial, or DATASET/dataset.png)")
    p.set_defaults(func=run_plot)


def load_one_trial(path: str):
    from isac_drake.data.trial_file import load_trial

    if not Path(path).exists():
        raise UsageError(f"trial file {path} does not exist")
    if Path(path).is_dir():
        raise UsageError(f"{path} is a folder; give one trial file (<trial_id>.h5)")
    return load_trial(path)  # TrialFileError (an IsacError) names the file and the problem


def run_plot(args) -> int:
    from isac_drake.apps.plots import default_png, plot_dataset, plot_trial

    source = Path(args.source)
    if not source.exists():
        raise UsageError(f"{source} does not exist")
    # checked before the work (the default too: it may sit in a read-only place)
    out = opt.output_file(args.out or default_png(source), "--out")
    out.parent.mkdir(parents=True, exist_ok=True)
    if source.is_dir():
        trials = load_trials(str(source))
        if not trials:
            raise UsageError(f"{source} holds no readable trial")
        drawn = plot_dataset(trials, out)
        counts = ", ".join(f"{c:+d} deg: {n}" for c, n in drawn["categories"].items())
        print(f"wrote {out}: {counts} trials")
    else:
        trial = load_one_trial(str(source))
        drawn = plot_trial(trial, out)
        print(f"wrote {out}: {len(drawn['groups'])} sensor groups, "
              f"{len(drawn['episodes'])} episodes")
    return EXIT_OK


def add_replay(sub) -> None:
    p = sub.add_parser("replay", help="replay a recorded trial from its joint positions",
                       parents=[opt.port_option()],
                       description="Draw a recorded trial again from its stored joint positions "
                                   "(no physics): live in Meshcat (the default) or Meldis, "
                                   "into a self-contained HTML page that plays it in any browser, "
                                   "or into a Rerun recording.")
    p.add_argument("trial", metavar="TRIAL_FILE")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--meshcat", action="store_true", help="in Meshcat (the URL is printed)")
    where.add_argument("--meldis", action="store_true",
                       help="over LCM to Meldis (start python -m pydrake.visualization.meldis first)")
    where.add_argument("--html", metavar="OUT.html", help="write a page that plays the trial")
    where.add_argument("--rerun", metavar="OUT.rrd",
                       help="write one Rerun recording of the trial (docs/rerun.md): the bus "
                            "channels, motor events, bodies, decisions and the servo's frames "
                            "on the timeline sim_time; open it with 'rerun OUT.rrd'. Needs "
                            "rerun-sdk (pip install 'isac_drake[rerun]'); OUT.rrd must not exist")
    p.add_argument("--speed", type=opt.positive_float, default=1.0, metavar="X",
                   help="times real time (default: %(default)s)")
    p.set_defaults(func=run_replay)


def run_replay(args) -> int:
    from isac_drake.apps.replay import TrialReplay
    from isac_drake.data.atomic import write_text_atomic

    if args.rerun:
        return _write_rerun(args)
    out = opt.output_file(args.html, "--html") if args.html else None
    trial = load_one_trial(args.trial)
    if out is not None:
        with _drake_warnings_only():  # the page is a file: its server is not announced
            meshcat = opt.start_meshcat(args.port)
        page = TrialReplay(trial, "html", meshcat=meshcat).html()
        write_text_atomic(out, page)  # its folder too, if need be
        print(f"wrote {out} ({len(page) // 1024} KiB): open it in a browser to play "
              f"{trial.trial_id}")
        return EXIT_OK
    if args.meldis:
        from pydrake.lcm import DrakeLcm

        replay = TrialReplay(trial, "meldis", lcm=DrakeLcm())
        print(f"replaying {trial.trial_id} over LCM for Meldis at {args.speed:g}x", flush=True)
    else:
        meshcat = opt.start_meshcat(args.port)
        replay = TrialReplay(trial, "meshcat", meshcat=meshcat)
        print(f"Meshcat: {meshcat.web_url()}", flush=True)
        print(f"replaying {trial.trial_id} at {args.speed:g}x", flush=True)
    n = replay.play(args.speed)
    print(f"{n} frames, {trial.joint_times[-1]:.2f} s of trial")
    return EXIT_OK


def _write_rerun(args) -> int:
    import time

    from isac_drake.apps.rerun_log import _rerun, write_rerun

    out = Path(args.rerun)
    if out.suffix != ".rrd":
        raise UsageError(f"--rerun {out}: a Rerun recording's name ends in .rrd")
    if out.exists() or out.is_symlink():  # never a recording replaced by mistake
        raise UsageError(f"--rerun {out} already exists (remove it, or give another name)")
    opt.output_file(out, "--rerun")
    _rerun()  # before loading the trial: the missing package is the one thing to say
    trial = load_one_trial(args.trial)
    start = time.perf_counter()
    with _drake_warnings_only():
        done = write_rerun(trial, out)
    print(f"wrote {done.path} ({done.path.stat().st_size // 1024} KiB, "
          f"{time.perf_counter() - start:.1f} s): {done.channels} channels, "
          f"{done.motor_events} motor events, {done.bodies} bodies "
          f"({done.geometries} shapes), {done.decisions} decisions, "
          f"{done.servo_frames} servo frames of {trial.trial_id}")
    for warning in done.warnings:
        print(f"not drawn: {warning}")
    print(f"open it: rerun {done.path}")
    return EXIT_OK
