"""The first hour's quiet mistakes: what the command line refuses or
accepts that it used to take without a word (or refuse with argparse's)."""

from __future__ import annotations

import pytest

from isac_drake.apps import cli
from test_batch import fake_sim  # noqa: F401  (a fixture)


def test_learn_refuses_autonomous_trials_naming_how_many_and_the_folder(tmp_path, capsys):
    from isac_drake.data.dataset import write_manifest
    from isac_drake.data.trial_file import save_trial
    from synthetic_trials import make_trial

    data = tmp_path / "auto"
    for c in (0, 10, -10):
        for r in range(3):
            trial = make_trial(c, r)
            if r == 0:  # recorded by the autonomous controller
                trial = trial.replace(operator={**trial.operator, "reflex": 1.0})
            save_trial(trial, data)
    write_manifest(data)
    model = tmp_path / "smc.h5"
    assert cli.main(["learn", str(data), "--out", str(model)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{data}: 3 of 9 trials are autonomous" in err[0]
    assert "--outcomes DIR" in err[0] and "--allow-autonomous" in err[0]
    assert not model.exists()
    assert cli.main(["learn", str(data), "--out", str(model), "--allow-autonomous",
                     "--signal-set", "ft6"]) == 0
    assert "learning from 3 autonomous trials among 9 (--allow-autonomous)" in \
        capsys.readouterr().out


@pytest.mark.parametrize("argv, joined", [
    (["teleop", "--categories", "-10,0,10"], ["teleop", "--categories=-10,0,10"]),
    (["autonomous", "--rolls", "-15,0,15", "--seed", "1"],
     ["autonomous", "--rolls=-15,0,15", "--seed", "1"]),
    (["autonomous", "--rolls", "-5"], ["autonomous", "--rolls=-5"]),
    (["autonomous", "--rolls", "--seed"], ["autonomous", "--rolls", "--seed"]),  # no value
])
def test_a_list_of_rolls_may_start_with_a_minus_without_an_equals_sign(argv, joined):
    assert cli.join_number_lists(argv) == joined


def test_categories_without_the_equals_sign_teach_those_rolls(tmp_path, fake_sim, capsys):
    argv = ["teleop", "--out", str(tmp_path / "out"), "--no-progress", "-n", "1",
            "--layout", "fixed", "--categories", "-10,0,10"]
    from isac_drake.data.dataset import load_dataset

    assert cli.main(argv) == 0, capsys.readouterr().err
    assert sorted({t.category for t in load_dataset(tmp_path / "out")}) == [-10, 0, 10]


def test_counts_take_their_number():
    from isac_drake.studies.wording import plural

    assert plural(1, "trial") == "1 trial" and plural(2, "trial") == "2 trials"
    assert plural(1, "held-out position") == "1 held-out position"
    assert plural(0, "category", "categories") == "0 categories"


def test_an_interrupted_study_says_how_to_resume_once(tmp_path, monkeypatch, capsys):
    from pathlib import Path

    import isac_drake.studies.experiment.run as study
    from isac_drake.runs.results import BatchInterrupted, BatchResult

    def interrupted(*args, **kwargs):
        raise BatchInterrupted(BatchResult(out_dir=Path(tmp_path / "teleop"), planned=24))

    monkeypatch.setattr(study, "run_study", interrupted)
    assert cli.main(["experiment", "--quick", "--out", str(tmp_path / "s")]) == 130
    err = capsys.readouterr().err
    assert err.count("to resume") == 1 and "run the same command again to resume the study" in err
