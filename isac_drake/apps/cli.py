"""`isac-smc`, the command line: it parses, calls the library and prints.

    isac-smc teleop --trials-per-category 5 --out isac_dataset --jobs 8

Every subcommand is an `add_<name>(sub)` that declares its arguments (the
options several share come from argparse parent parsers in `options`) and a
`run_<name>(args) -> int` that does the work, in `commands_*.py`; register
the first in `build_parser`. Exit codes: 0 done, 1 some trials failed or
are unusable, 2 a user mistake (an `isac_drake.errors.IsacError`: one line
``isac-smc: error: ...`` on stderr), 130 interrupted by Ctrl-C. Any other
exception is a bug and keeps its traceback.
"""

from __future__ import annotations

import argparse
import re
import sys

from isac_drake import __version__
from isac_drake.apps import (commands_batch, commands_data, commands_smc, commands_study,
                             commands_view)
from isac_drake.apps.options import EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE, PROG, UsageError, one_line
from isac_drake.errors import IsacError


class _Parser(argparse.ArgumentParser):
    """argparse that raises UsageError instead of printing usage and exiting."""

    def error(self, message: str):
        raise UsageError(f"{message} (see '{self.prog} --help')")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog=PROG,
        description="ISAC humanoid in Drake: sensory-motor coordination "
                    "learned from teleoperation.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(title="commands", dest="command", metavar="COMMAND",
                                required=True, parser_class=_Parser)
    commands_batch.add_teleop(sub)
    commands_smc.add_learn(sub)
    commands_smc.add_evaluate(sub)
    commands_batch.add_autonomous(sub)
    commands_study.add_experiment(sub)
    commands_study.add_lean_world(sub)
    commands_view.add_interactive(sub)
    commands_view.add_plot(sub)
    commands_view.add_replay(sub)
    commands_data.add_export(sub)
    return parser


# Options whose value is a list of numbers that may start with a minus sign.
_NUMBER_LISTS = ("--rolls", "--categories")
_NUMBER_LIST = re.compile(r"^-?\d+(\.\d+)?(,-?\d+(\.\d+)?)*$")


def join_number_lists(argv: list[str]) -> list[str]:
    """`--rolls -10,0,10` as `--rolls=-10,0,10`: argparse takes a value that
    starts with '-' (and is not one number) for an option."""
    out, i = [], 0
    while i < len(argv):
        a = argv[i]
        if a in _NUMBER_LISTS and i + 1 < len(argv) and _NUMBER_LIST.match(str(argv[i + 1])):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
        else:
            out.append(a)
            i += 1
    return out


def main(argv: list[str] | None = None, *, trial_fn=None) -> int:
    """Runs the command line `argv` (default: sys.argv[1:]). trial_fn: the
    function that simulates one teleoperated trial (default:
    `isac_drake.runs.trial_functions.simulate_trial`; see `run_batch`)."""
    parser = build_parser()
    try:
        args = parser.parse_args(join_number_lists(sys.argv[1:] if argv is None else list(argv)))
    except UsageError as e:
        _error(e)
        return EXIT_USAGE
    except SystemExit as e:  # --help, --version
        return e.code if isinstance(e.code, int) else EXIT_OK
    if trial_fn is None and args.command in ("teleop", "experiment"):
        from isac_drake.runs.trial_functions import simulate_trial as trial_fn
    args.trial_fn = trial_fn
    try:
        return args.func(args)
    except IsacError as e:
        _error(e)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def _error(message: object) -> None:
    print(f"{PROG}: error: {one_line(message)}", file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
