"""`isac-smc autonomous` and `isac-smc experiment`: bad input, and the
`--quick` study end to end (marked e2e; part of the default run)."""

from __future__ import annotations

import dataclasses
import json

import h5py
import numpy as np
import pytest

from isac_drake.apps import cli
from isac_drake.apps.cli import main
from isac_drake.smc.model import learn
from isac_drake.smc.model_file import save_model

from synthetic_trials import make_trial  # on other channels than the station's


@pytest.fixture(scope="module")
def model_file(verdict_model, tmp_path_factory):
    return save_model(verdict_model, tmp_path_factory.mktemp("model") / "smc.h5")


def _run(capsys, *args):
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_autonomous_runs_and_writes_the_json(model_file, tmp_path, capsys):
    js = tmp_path / "a.json"
    code, out, err = _run(capsys, "autonomous", "--model", model_file, "--trials", 2,
                          "--rolls=10", "--jobs", 1, "--json", js, "--no-progress",
                          "--out", tmp_path / "trials")
    assert code == 0, err
    assert "reflex on" in out and "+10.0°" in out
    summary = json.loads(js.read_text())
    assert summary["reflex"] is True and summary["trials"] == 2
    entry = summary["by_roll"]["10"]
    assert entry["trials"] == 2
    assert 0.0 <= entry["success_rate"] <= 1.0 and 0.0 <= entry["classified_correctly"] <= 1.0
    assert summary["success_rate"] == entry["success_rate"]
    assert len(list((tmp_path / "trials").glob("*.h5"))) == 2


@pytest.mark.parametrize("version", [1, 4])
def test_older_model_file_is_refused_with_what_to_do(model_file, tmp_path, capsys, version):
    old = tmp_path / "old.h5"
    old.write_bytes(model_file.read_bytes())
    with h5py.File(old, "a") as f:
        f.attrs["format_version"] = version  # 4: the roll regression, before the estimate's
    out = tmp_path / "out"
    code, _, err = _run(capsys, "autonomous", "--model", old, "--trials", 1, "--out", out)
    assert code == 2
    assert "old.h5" in err and f"format version {version}" in err and "isac-smc learn" in err
    assert err.count("\n") == 1  # one line
    assert not out.exists()  # nothing half-written


def test_a_model_without_a_window_is_refused_for_the_estimates_verdict(smc_model, tmp_path,
                                                                       capsys):
    path = save_model(smc_model, tmp_path / "few.h5")  # 6 trials: no window shown
    code, _, err = _run(capsys, "autonomous", "--model", path, "--trials", 1)
    assert code == 2 and err.count("\n") == 1
    assert "few.h5 cannot give the estimate's verdict" in err and "autonomy.method" in err


def test_model_of_another_bus_is_refused_naming_the_channels(tmp_path, capsys):
    from isac_drake.data.trial import Channel

    def renamed(t):  # a bus whose last touch sensor is called otherwise
        return t.replace(channels=t.channels[:-1] + (Channel("touch_3", "N", "S7"),))

    trials = [renamed(make_trial(c, r)) for c in (0, 10, -10) for r in range(3)]
    path = save_model(learn(trials, signal_set="ft6"), tmp_path / "other.h5")
    code, _, err = _run(capsys, "autonomous", "--model", path, "--trials", 1)
    assert code == 2
    assert "does not fit this station's sensor bus" in err
    assert "missing touch_3" in err and "unexpected touch_2" in err
    assert err.count("\n") == 1  # one line


def test_model_without_a_motor_program_is_refused(smc_model, tmp_path, capsys):
    path = save_model(smc_model.__class__(**{**vars(smc_model), "program": None,
                                              "program_problem": "no successful trial"}),
                      tmp_path / "np.h5")
    code, _, err = _run(capsys, "autonomous", "--model", path, "--trials", 1)
    assert code == 2 and "has no motor program (no successful trial)" in err


@pytest.mark.parametrize("args, message", [
    (["--model", "missing.h5"], "no such file"),
    (["--model", "m.h5", "--rolls=ten"], "whole degrees"),
    (["--model", "m.h5", "--rolls=90"], "within +/-45"),
    (["--model", "m.h5", "--trials", "0"], "at least 1"),
    (["--model", "m.h5", "--rolls=10", "--sweep", "roll"], "not allowed with"),
    (["--model", "m.h5", "--sweep", "twist"], "invalid choice"),
    ([], "--model"),
])
def test_autonomous_user_mistakes_exit_2(args, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = _run(capsys, "autonomous", *args)
    assert code == 2 and message in err


def test_experiment_refuses_a_file_as_output(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    code, _, err = _run(capsys, "experiment", "--out", f, "--quick")
    assert code == 2 and "is a file" in err


@pytest.mark.e2e
def test_quick_experiment_end_to_end(tmp_path, capsys):
    """The quick study with the commanded-error diagnostics too: every stage
    runner once, on real simulations (the lean worlds and the commanded
    errors checked by the helpers below)."""
    out = tmp_path / "study"
    code, stdout, err = _run(capsys, "experiment", "--quick", "--commanded-errors", "--out", out,
                             "--no-progress")
    assert code == 0, err
    assert "with the reflex" in stdout and "the leaning pole: the default" in stdout
    results = json.loads((out / "results.json").read_text())
    assert results["format"] == "isac_drake.experiment"
    assert set(results["autonomous"]) == {"no_reflex", "reflex", "reflex_category", "s1_rule"}
    for name, summary in results["autonomous"].items():
        assert summary["reflex"] is (name != "no_reflex")
        assert set(summary["by_roll"]) == {"-15", "-10", "0", "10", "15"}
        for entry in summary["by_roll"].values():
            assert {"trials", "success_rate", "classified_correctly"} <= set(entry)
    assert set(results["evaluation"]["tables"]) == {"lag0", "maxlag", "corr_less_auto", "svd",
                                                     "mlp", "estimate"}
    report = (out / "report.md").read_text()
    for figure in results["figures"]:
        assert (out / figure).stat().st_size > 1000 and f"]({figure})" in report
    assert (out / "evaluation" / "report.md").exists() and (out / "smc_model.h5").exists()
    assert "Category estimation" in report and "with the reflex" in report
    # What physics and learning made of it, above floors with a margin for noise
    # (a few trials per cell: the floors say "works", not the study's figures).
    # (the operator errs as a person does: an aligned grasp may fail too)
    cats = results["teleop"]["categories"]
    assert cats["0"]["success_rate"] >= 0.25
    assert cats["0"]["success_rate"] > max(cats["10"]["success_rate"], cats["-10"]["success_rate"])
    lag0 = results["evaluation"]["tables"]["lag0"]["ft6"]
    assert lag0["mean"] > 0.4 and lag0["ci95"][0] < lag0["mean"] < lag0["ci95"][1] + 1e-12
    # The closed loop acts at the fixed pole: lag0's verdict corrected by its
    # category beats no reflex, and the S1 rule, which reads the roll the
    # robot commanded, holds every seen roll (the comparison the reflex needs there)
    auto = results["autonomous"]
    rate = {k: np.mean([e["success_rate"] for r, e in s["by_roll"].items() if r in
                        ("-10", "0", "10")]) for k, s in auto.items()}
    assert rate["reflex_category"] > rate["no_reflex"]
    assert rate["s1_rule"] >= rate["reflex_category"]
    # what the estimate's verdict may correct is said beside the runs
    assert "The model's acceptance windows:" in report.split("## 4.")[1].split("## 5.")[0]
    _check_the_lean_worlds(out, results, report, stdout)
    _check_the_commanded_errors(out, results, report)


def _check_the_lean_worlds(out, results: dict, report: str, stdout: str) -> None:
    """The quick study's two lean worlds, the pole's and then the tube's."""
    from isac_drake.data.trial_file import load_trial
    from isac_drake.studies.config import quick_config
    from isac_drake.studies.lean_world.arms import DEFAULT_CANDIDATES, arm_names

    # The leaning pole: every arm on the same draws, the sweeps as practice
    lw = results["lean_world"]
    arms = arm_names(bound_arms=False)  # the bound-only arms need --bound-arms
    assert lw["default"] in DEFAULT_CANDIDATES and tuple(lw["arms"]) == arms
    config = quick_config().lean_world
    assert lw["arms"][lw["default"]]["n"] == config.n_default
    assert all(a["n"] == config.n_arm for n, a in lw["arms"].items() if n != lw["default"])
    assert all(m["n"] == config.n_arm for m in lw["margins"].values())
    seen = set()
    for name in arms:  # the same draws: the same poles and leans in every arm
        first = load_trial(sorted((out / "lean_world" / "autonomous" / name).glob("*.h5"))[0])
        seen.add((first.pole.true_xy, first.pole.lean_deg))
    assert len(seen) == 1, seen
    sweep = [load_trial(f) for f in sorted((out / "lean_world" / "sweep_roll").glob("*.h5"))]
    assert sorted(t.pole.lean_deg[0] for t in sweep) == list(config.sweeps()["roll"])
    assert not any(t.draws.get("reflex", False) for t in sweep)
    assert lw["practice"]["trials"] >= len(sweep) - 1
    assert (out / "lean_world" / "practice" / "smc_model.h5").exists()
    section = report.split("## 6. The leaning pole")[1]
    assert "### Where the grasp holds" in section and "**Practice**" in section
    assert "McNemar" in section and "the oracle" in section
    assert "`--bound-arms` runs them" in section  # the arms left out, named
    assert "- **The leaning pole**" in report.split("## 1.")[0]  # its targets at a glance
    for name in ("lean_arms.png", "lean_estimate.png", "lean_sweeps.png"):
        assert f"lean_world/{name}" in results["figures"]
    # The tube's lean world after the pole's: its own folder, section and targets
    tw, tube = results["tube_world"], quick_config().tube_world
    assert tw["object"].startswith("tube, ") and tuple(tw["arms"]) == arms
    assert tw["default"] in DEFAULT_CANDIDATES
    assert tw["arms"][tw["default"]]["n"] == tube.n_default
    assert all(a["n"] == tube.n_arm for n, a in tw["arms"].items() if n != tw["default"])
    recorded = results["config"]["tube_world"]
    assert recorded["layers"] == list(tube.layers) and recorded["seed"] == results["config"]["seed"]
    assert set(tw["seconds"]) == set(lw["seconds"])  # its stages timed under the same names
    first = load_trial(sorted((out / "tube_world" / "autonomous" / tw["default"]).glob("*.h5"))[0])
    assert first.pole.kind == "tube"
    assert (out / "tube_world" / "report.md").exists()
    assert json.loads((out / "tube_world" / "results.json").read_text())["default"] == tw["default"]
    pole_section, tube_section = section.split("## 7. The leaning tube")
    assert "tube_world/" not in pole_section and "](lean_world/" not in tube_section
    assert "](tube_world/lean_arms.png)" in tube_section and "McNemar" in tube_section
    assert "[tube_world/](tube_world/report.md)" in tube_section
    assert "- **The leaning tube** (section 7" in report.split("## 1.")[0]
    for name in ("lean_arms.png", "lean_estimate.png", "lean_sweeps.png"):
        assert f"tube_world/{name}" in results["figures"]
    assert "the leaning tube: the default" in stdout and "tube_default_held" in results["targets"]


def _check_the_commanded_errors(out, results: dict, report: str) -> None:
    """The quick study's --commanded-errors: the open world, the reach errors."""
    from isac_drake.studies.config import quick_config
    from isac_drake.studies.plan import study_plan

    ow = results["open_world"]
    assert ow["localization"]["not_found"] == 0 and ow["localization"]["error_mm"]["max"] < 20.0
    assert ow["autonomous"]["reflex"]["success"]["rate"] >= ow["autonomous"]["no_reflex"][
        "success"]["rate"]
    lo, hi = ow["autonomous"]["reflex"]["success"]["ci95"]
    assert 0.0 <= lo < hi <= 1.0  # a Wilson interval: never zero width
    # Reach errors: the sweeps' ends and middle, and every drawn trial recorded
    re = results["reach_errors"]
    # the sweep with the reflex is --sweeps' diagnostic, not the default plan's
    assert set(re["sweeps"]) == {"roll", "pitch", "yaw"} and set(re["sweeps"]["roll"]) == {
        "no_reflex"}
    commanded = dataclasses.replace(quick_config(), commanded_errors=True)
    assert [s["trials"] for s in results["stages"]] == [s.trials for s in study_plan(commanded)]
    drawn = next(k for k, s in enumerate(study_plan(commanded)) if s.name == "reach_drawn_reflex")
    assert "## The stages" in report
    assert f"| {drawn + 1} | reach errors: drawn errors, with the reflex | 2 |" in report
    for axis, runs in re["sweeps"].items():
        rows = runs["no_reflex"][f"by_{axis}"]
        assert set(rows) == {"-25", "0", "25"} and rows["0"]["success_rate"] == 1.0
        # 25 deg of roll or yaw: far outside any grasp's window. Pitched 25 deg
        # up, the hand can hook the pole on one pad (this draw: finger_1 alone
        # at 1.5 N, 3.5 mm of slip), which the judge's thresholds count as held.
        ends = [rows[k]["success_rate"] for k in ("-25", "25")]
        assert min(ends) == 0.0 if axis == "pitch" else ends == [0.0, 0.0]
    for run in re["drawn"].values():
        assert run["trials"] == 2 and run["axis"] == "roll" and run["by_roll_bin"]
    assert re["drawn"]["reflex"]["success_rate"] >= re["drawn"]["no_reflex"]["success_rate"]
    assert "success_vs_roll.png" in results["figures"]
    assert "estimate_calibration.png" in results["figures"]
    # the estimate's verdict: its estimator, windows from the sweeps, calibration
    est = re["estimator"]
    assert est["outcome_trials"] == 3 * 3 and set(est["axes"]) == {"roll", "pitch", "yaw"}
    assert (out / re["model_path"]).exists()
    cal = re["drawn"]["reflex"]["estimate_calibration"]["first"]
    assert cal["n"] == 2 and 0.0 <= cal["roll"]["coverage90"] <= 1.0
    assert "inside_window_mean_corrections" in results["targets"]
    assert "## Reach errors as they come" in report


def test_experiment_dry_run_prints_the_plan_and_writes_nothing(tmp_path, capsys):
    calls = []

    def one_trial(scenario_text, spec, visualize):
        calls.append(spec.trial_id)

    out = tmp_path / "study"
    assert cli.main(["experiment", "--dry-run", "--out", str(out)], trial_fn=one_trial) == 0
    text = capsys.readouterr().out
    assert "90 trials" in text and "70 trials" in text and "35 trials" in text
    assert "126 trials" in text  # the jig's teaching
    assert "51 trials" in text and "39 trials" in text  # the lean's roll and pitch swept
    assert "500 trials" in text  # every arm on the same draws: 200 + 5 x 60
    assert "open world" not in text and "reach errors" not in text  # --commanded-errors'
    # the tube's lean world after the pole's, its stages named for it
    assert "  13. tube world: teaching on the jig, 9 positions x 7 leans x 2" in text
    assert "  18. tube world: every arm on the same draws, the default on 200" in text
    assert "1852 simulated trials in all" in text and "  19. the report" in text
    assert "estimate: about" in text and "per teleoperated trial" in text
    assert calls == ["roll+00_0000"]  # one calibration trial, nothing else
    assert not out.exists()
    # --bound-arms: the two arms that only confirm a bound, 60 draws each
    assert cli.main(["experiment", "--dry-run", "--bound-arms", "--out", str(out)],
                    trial_fn=one_trial) == 0
    text = capsys.readouterr().out
    assert "the 7 others on the first 60" in text and text.count("620 trials") == 2
    assert "2092 simulated trials in all" in text  # in the pole's lean world and the tube's
    # --sweeps: the sweeps as a diagnostic, 10 per value, the roll with the reflex too
    assert cli.main(["experiment", "--dry-run", "--sweeps", "--out", str(out)],
                    trial_fn=one_trial) == 0
    text = capsys.readouterr().out
    assert "210 trials" in text and "roll sweep, with the reflex" in text
    assert "3208 simulated trials in all" in text  # with the commanded errors it implies


def test_a_model_taught_on_the_pole_is_refused_for_the_tube(model_file, tmp_path, capsys):
    scenario = tmp_path / "tube.yaml"
    scenario.write_text("object: !Tube {stock: 30x30x2}\n")
    code, _, err = _run(capsys, "autonomous", "--model", model_file, "--trials", 1,
                        "--scenario", scenario, "--out", tmp_path / "out")
    assert code == 2 and err.count("\n") == 1
    assert ("smc.h5 was taught on the pole, 20 mm radius; this scenario's object is the "
            "tube, 30x30x2") in err
    assert not (tmp_path / "out").exists() or not list((tmp_path / "out").iterdir())
