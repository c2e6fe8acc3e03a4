"""The studies' commands: `isac-smc experiment` (the whole study) and
`isac-smc lean-world` (the leaning pole alone)."""

from __future__ import annotations

import dataclasses
import sys

from isac_drake.apps import options as opt
from isac_drake.apps.options import EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK, PROG


# ----------------------------------------------------------- experiment ----


def add_experiment(sub) -> None:
    p = sub.add_parser(
        "experiment", help="the whole study on built-in defaults, into one report",
        parents=[opt.batch_options("study seed")],
        description="Teleoperated dataset, SMC learning, the paper's evaluation (Tables 2-6, "
                    "Figures 6-7), autonomous runs with and without the reflex over seen "
                    "(-10, 0, +10) and unseen (+/-5, +/-15 deg) rolls at the paper's pole "
                    "(where the robot commands its own wrist roll), and the leaning pole: "
                    "poles anywhere in reach leaning by a hidden roll and pitch, taught on a "
                    "jig, the lean swept, then aiming upright, by the head camera's fit and "
                    "by the truth, with and without the reflex, on the same draws; then the "
                    "same for the square tube, leaning and turned about its axis: "
                    "DIR/report.md with figures and DIR/results.json. 1852 trials (--dry-run "
                    "lists the stages; BENCHMARKS.md); --quick: 147. Re-running resumes: "
                    "finished trials are kept, and the model and the evaluation reused when "
                    "their inputs are unchanged.")
    _study_options(p, "isac_experiment")
    _bound_arms_option(p, "240 trials more: 120 in each lean world, the pole's and the tube's")
    p.add_argument("--commanded-errors", action="store_true",
                   help="also the open world and the reach errors at an upright pole, where "
                        "the robot commands its own wrist error (S1 knows it): a diagnostic "
                        "of the previous studies (705 trials more)")
    p.add_argument("--sweeps", action="store_true",
                   help="with --commanded-errors (implied), the reach-error sweeps as a "
                        "diagnostic of their own: 10 trials per value instead of 3, and the "
                        "roll swept with the reflex too (651 trials more)")
    p.add_argument("--dry-run", action="store_true",
                   help="print the plan (trials per stage) and a time estimate from one "
                        "calibration trial simulated now; run nothing else, write nothing")
    p.set_defaults(func=run_experiment)


def run_experiment(args) -> int:
    from isac_drake.studies.config import SWEEPS, StudyConfig, quick_config
    from isac_drake.studies.experiment.run import run_study

    out = opt.output_folder(args.out, "--out")
    config = quick_config(args.seed) if args.quick else StudyConfig(seed=args.seed)
    worlds = {k: dataclasses.replace(getattr(config, k), bound_arms=args.bound_arms)
              for k in ("lean_world", "tube_world") if getattr(config, k) is not None}
    config = dataclasses.replace(config, **worlds)
    if args.commanded_errors or args.sweeps:
        config = dataclasses.replace(config, commanded_errors=True)
    if args.sweeps:
        config = dataclasses.replace(config, reach_errors=dataclasses.replace(
            config.reach_errors, **SWEEPS))
    if args.dry_run:
        return _dry_run(config, args)
    results, code = _run_a_study(run_study, out, config, args)
    if results is None:
        return code
    tg = results["targets"]
    this_run = " this run, resumed" if results.get("resumed") else ""
    print(f"report: {out / 'report.md'} ({results['seconds']['total']:.0f} s{this_run})")
    print(f"grasp success over rolls -10/0/+10: {100 * tg['reflex_success_seen_rolls']:.0f} % "
          f"with the reflex, {100 * tg['no_reflex_success_seen_rolls']:.0f} % without")
    for key, thing in (("lean", "pole"), ("tube", "tube")):
        if tg.get(f"{key}_default_held") is not None:
            print(f"the leaning {thing}: the default ({tg[f'{key}_default']}) held "
                  f"{_rate_ci(tg[f'{key}_default_held'], tg[f'{key}_default_ci95'])}; aiming "
                  f"upright {100 * tg[f'{key}_upright_reflex_held']:.0f} % with our reflex, "
                  f"{100 * tg[f'{key}_upright_no_reflex_held']:.0f} % without")
    if tg.get("open_world_reflex_success") is not None:
        print(f"open world, held-out poles: "
              f"{_rate_ci(tg['open_world_reflex_success'], tg['open_world_reflex_ci95'])} with "
              f"the reflex; camera error median {tg['localization_median_mm']:.2f} mm, 95th "
              f"percentile {tg['localization_p95_mm']:.2f} mm")
    for f in results["failures"]:
        opt.say(f"trial failed: {opt.one_line(f)}")
    return EXIT_FAILED if results["failures"] else EXIT_OK


def _rate_ci(rate: float, ci) -> str:
    """E.g. "97 % (95 % CI 93-99)"."""
    return f"{100 * rate:.0f} % (95 % CI {100 * ci[0]:.0f}-{100 * ci[1]:.0f})"


# ----------------------------------------------------------- lean world ----


def add_lean_world(sub) -> None:
    p = sub.add_parser(
        "lean-world", help="the leaning pole: teaching on a jig, then the arms side by side",
        parents=[opt.batch_options("study seed")],
        description="Every pole leans by a drawn roll and pitch, hidden from the robot "
                    "(diagrams/lean_world.yaml). Teaches on a jig at known leans (the operator "
                    "aims upright), learns, sweeps the lean's roll and pitch aiming upright "
                    "without the reflex (their outcomes join the acceptance windows), chooses "
                    "the default arm on draws of its own, then "
                    "runs every arm (aim upright with and without the paper's or our reflex, "
                    "the camera's lean fit with and without our reflex, the oracle) on the same "
                    "draws: DIR/report.md with figures and DIR/results.json. Re-running resumes. "
                    "776 trials (stages 7-12 of isac-smc experiment; 896 with --bound-arms; "
                    "BENCHMARKS.md); --quick: 60. --object tube: the same for the square "
                    "tube (diagrams/tube_world.yaml), turned by a drawn turn as well (stages "
                    "13-18 of isac-smc experiment).")
    _study_options(p, "isac_lean_world")
    _bound_arms_option(p, "120 trials more")
    p.add_argument("--object", choices=("pole", "tube"), default="pole",
                   help="the object that leans: the paper's pole (default) or the square "
                        "tube at a drawn turn about its axis (diagrams/tube_world.yaml)")
    p.set_defaults(func=run_lean_world_command)


def _study_options(p, out: str) -> None:
    """A study's output folder and its small version."""
    p.add_argument("--out", "-o", default=out, metavar="DIR",
                   help="output folder (default: %(default)s)")
    p.add_argument("--quick", action="store_true",
                   help="a small version (a few trials per stage) for smoke tests")


def _bound_arms_option(p, more: str) -> None:
    p.add_argument("--bound-arms", action="store_true",
                   help="also the lean world's arms that only confirm a bound: the camera's "
                        f"fit alone at 0.5x and 2x its optical-axis error ({more}; each held "
                        "60/60 at the pole in the study of 2026-12-18)")


def run_lean_world_command(args) -> int:
    from isac_drake.studies.config import WORLD_LAYERS, LeanWorldConfig, quick_lean_config
    from isac_drake.studies.lean_world.run import lean_world_stages, run_lean_world

    out = opt.output_folder(args.out, "--out")
    config = quick_lean_config(args.seed) if args.quick else LeanWorldConfig(seed=args.seed)
    config = dataclasses.replace(config, bound_arms=args.bound_arms,
                                 layers=WORLD_LAYERS[args.object])
    n = sum(s.trials for s in lean_world_stages(config))
    opt.say(f"the lean world: {n} trials into {out}")
    results, code = _run_a_study(run_lean_world, out, config, args)
    if results is None:
        return code
    d = results["arms"][results["default"]]
    lo, hi = d["held"]["ci95"]
    print(f"report: {out / 'report.md'}")
    print(f"default arm {results['default']}: held {d['held']['successes']}/{d['n']} "
          f"(95 % CI {100 * lo:.0f}-{100 * hi:.0f} %)")
    for f in results["failures"]:
        opt.say(f"trial failed: {opt.one_line(f)}")
    return EXIT_FAILED if results["failures"] else EXIT_OK


def _run_a_study(run, out, config, args):
    """(results, None) of `run(out, config, ctx)` on the batch executor, or
    (None, exit code) when it was interrupted (resumable) or refused."""
    from isac_drake.runs.results import BatchInterrupted
    from isac_drake.studies.config import StudyError
    from isac_drake.studies.context import StudyContext

    try:
        with opt.batch_executor(args, shared=True) as executor:
            return run(out, config, StudyContext.from_options(args, executor=executor)), None
    except BatchInterrupted as e:
        opt.say(f"{e.progress}; run the same command again to resume the study")
        return None, EXIT_INTERRUPTED
    except StudyError as e:
        print(f"{PROG}: error: {opt.one_line(e)}", file=sys.stderr)
        return None, EXIT_FAILED


def _dry_run(config, args) -> int:
    """The study's plan, and its estimate from one trial simulated now."""
    from isac_drake.runs.planning import plan_batch
    from isac_drake.sim.scenario import TELEOP_SCENARIO
    from isac_drake.studies.plan import calibrate, describe, study_plan

    plan = study_plan(config)
    print(f"the study{' (--quick)' if args.quick else ''} into {args.out}:")
    print("\n".join(describe(plan)))
    print("calibrating: one teleoperated trial...", flush=True)
    spec = plan_batch(1, config.seed)[0]
    seconds = calibrate(args.trial_fn, opt.scenario_text(None, TELEOP_SCENARIO), spec)
    print(describe(plan, seconds_per_trial=seconds, workers=args.jobs)[-1])
    if args.dask is not None and args.dask != "local":
        print("(on a cluster, divide by its number of workers instead of --jobs)")
    return EXIT_OK
