"""The public API (`import isac_drake as isac`): what it refuses, what it
returns, and that loading and learning need no Drake. The README's example
runs it end to end (tests/test_readme.py)."""

from __future__ import annotations

import subprocess
import sys
import typing
from pathlib import Path

import pytest

import isac_drake as isac
from isac_drake.errors import IsacError

TESTS = Path(__file__).resolve().parent


def test_every_public_function_has_a_docstring_and_type_hints():
    for name in isac.api.__all__:
        fn = getattr(isac, name)
        assert fn is getattr(isac.api, name) and fn.__doc__, name
        hints = typing.get_type_hints(fn, vars(isac.api) | _checking_names())
        assert "return" in hints, name


def _checking_names() -> dict:
    from isac_drake.data.dataset import Dataset
    from isac_drake.data.lerobot_export import LeRobotExport
    from isac_drake.data.trial import Trial
    from isac_drake.sim.scenario import Scenario
    from isac_drake.smc.model import SmcModel

    return {"Dataset": Dataset, "Trial": Trial, "Scenario": Scenario, "SmcModel": SmcModel,
            "LeRobotExport": LeRobotExport}


@pytest.mark.parametrize("call, needle", [
    (lambda tmp: isac.load_scenario(kind="teleoperated"), "kind must be one of 'teleop'"),
    (lambda tmp: isac.run_teleop(tmp / "d", layout="grd"), "layout must be one of"),
    (lambda tmp: isac.run_autonomous(tmp / "m.h5", tmp / "a", poles="anywhere"),
     "poles must be one of 'region', 'fixed'"),
    (lambda tmp: isac.run_autonomous(tmp / "missing.h5", tmp / "a"), "missing.h5"),
    (lambda tmp: isac.load_dataset(tmp / "nothing"), "nothing"),
    (lambda tmp: isac.run_teleop(tmp / "d", trials_per_roll=0), "must be >= 1, got 0"),
])
def test_a_mistake_is_an_isac_error_that_says_what_to_change(tmp_path, call, needle):
    with pytest.raises(IsacError, match=needle.replace("(", r"\(").replace(")", r"\)")):
        call(tmp_path)
    assert not (tmp_path / "d").exists() and not (tmp_path / "a").exists()


def test_a_user_scenario_file_for_an_autonomous_run_keeps_the_autonomous_defaults(tmp_path):
    mine = tmp_path / "mine.yaml"
    mine.write_text("servo: !OpenLoopServo {}\n")
    autonomous = isac.load_scenario(mine, kind="autonomous")
    assert autonomous.servo.name == "open_loop" and autonomous.max_duration_s == 25.0
    assert isac.load_scenario(mine).max_duration_s == 15.0


def test_learning_refuses_autonomous_trials_and_learns_from_a_list(tmp_path):
    sys.path.insert(0, str(TESTS))
    from synthetic_trials import make_trial

    trials = [make_trial(c, r) for c in (0, 10, -10) for r in range(3)]
    model = isac.learn(trials, out=tmp_path / "smc.h5", signal_set="ft6")
    assert isac.load_model(tmp_path / "smc.h5").categories == model.categories == (-10, 0, 10)
    auto = trials[0].replace(draws={**trials[0].draws, "reflex": True})
    with pytest.raises(IsacError, match="1 of 9 trials are autonomous"):
        isac.learn([auto, *trials[1:]])


def test_loading_and_learning_run_without_drake(tmp_path):
    """A machine without Drake loads a dataset and learns: the API imports
    the simulation only in the functions that simulate."""
    code = f"""
import sys
sys.path.insert(0, {str(TESTS)!r})
sys.modules["pydrake"] = None  # any import of Drake fails
import isac_drake as isac
from isac_drake.data.dataset import write_manifest
from isac_drake.data.trial_file import save_trial
from synthetic_trials import make_trial
for c in (0, 10, -10):
    for r in range(3):
        save_trial(make_trial(c, r), {str(tmp_path)!r})
write_manifest({str(tmp_path)!r})
data = isac.load_dataset({str(tmp_path)!r})
print(len(data), isac.learn(data, signal_set="ft6").categories)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "9 (-10, 0, 10)"


def test_a_batch_that_lost_trials_says_which_and_that_a_rerun_resumes(tmp_path):
    from isac_drake.runs.results import BatchResult, TrialFailure

    result = BatchResult(out_dir=tmp_path, planned=4, saved=["a", "b"],
                         failures=[TrialFailure("c", "RuntimeError: boom")])
    with pytest.raises(IsacError, match=r"1 of 4 teleoperated trials are not in .*c: "
                                        r"RuntimeError: boom.*runs the missing ones again"):
        isac.api._finished(result, "teleoperated")
    result.failures = [TrialFailure("c", "BrokenProcessPool: a process died")]
    with pytest.raises(IsacError, match='if __name__ == "__main__"'):
        isac.api._finished(result, "teleoperated")


@pytest.mark.slow
def test_one_trial_needs_no_id():
    first = isac.simulate_trial(roll_deg=10, seed=3)
    assert first.trial_id == "roll+10_seed3" and first.category == 10
    assert first.signals.shape[1] == 19 and first.outcome is not None
