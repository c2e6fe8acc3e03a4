"""The lean world (studies/lean_world): its scenarios, arms, stages and
sweeps (end to end: the quick study's test in test_cli_autonomous.py)."""

from __future__ import annotations

import dataclasses

from isac_drake.studies.lean_world.arms import ARMS, BOUND_ARMS, DEFAULT_CANDIDATES, arm_names
from isac_drake.studies.config import LeanWorldConfig
from isac_drake.sim.configs import (
    AimCameraLean, AimOracle, AimUpright, DecideByClassifier, DecideByEstimate)
from isac_drake.studies.lean_world.run import lean_scenario, lean_world_stages


def test_the_lean_worlds_scenarios_lean_the_pole_and_aim_as_each_arm_says():
    teach, auto = lean_scenario(teaching=True), lean_scenario(teaching=False)
    assert teach.teaching.misalignment == "lean" and auto.autonomy.misalignment == "lean"
    assert auto.object.region.size == teach.object.region.size  # the whole pole region
    aims = {name: arm.scenario(auto)[0].autonomy.aim for name, arm in ARMS.items()}
    assert isinstance(aims["oracle"], AimOracle) and isinstance(aims["camera_reflex"], AimCameraLean)
    assert isinstance(aims["upright_reflex"], AimUpright) and "oracle" not in DEFAULT_CANDIDATES
    assert isinstance(auto.autonomy.aim, AimUpright)  # the arms change a copy
    assert ARMS["upright_paper_reflex"].scenario(auto)[0].autonomy.method == DecideByClassifier(
        name="lag0", correction="category", templates="pooled")
    assert isinstance(ARMS["upright_reflex"].scenario(auto)[0].autonomy.method, DecideByEstimate)


def test_the_tube_world_is_the_lean_world_with_a_turned_tube():
    """--object tube: the same jig, draws and arms, the object a tube whose
    turn every trial draws (teaching and autonomy alike)."""
    from isac_drake.sim.configs import Tube
    from isac_drake.studies.config import TUBE_WORLD, WORLD_LAYERS

    assert WORLD_LAYERS["tube"] == TUBE_WORLD and WORLD_LAYERS["pole"] == ("lean_world.yaml",)
    pole = lean_scenario(teaching=True)
    for teaching in (True, False):
        tube = lean_scenario(teaching=teaching, layers=TUBE_WORLD)
        assert isinstance(tube.object, Tube) and tube.object.turn_drawn
        assert tube.object.region.size == pole.object.region.size
        assert tube.teaching.misalignment == "lean"
    config = LeanWorldConfig(layers=TUBE_WORLD)
    assert [s.trials for s in lean_world_stages(config)] == [
        s.trials for s in lean_world_stages(LeanWorldConfig())]
    # its stages, failures and folder named for the tube; the pole's as they always were
    assert (config.object_name, config.world, config.stage_prefix) == ("tube", "tube", "tube_")
    pole = LeanWorldConfig()
    assert (pole.object_name, pole.world, pole.stage_prefix) == ("pole", "lean", "lean_")
    assert LeanWorldConfig(layers=("crate_world.yaml",)).stage_prefix == "crate_"
    assert [s.name for s in lean_world_stages(config)] == [
        "tube_teleop", "tube_learn", "tube_sweep_roll", "tube_sweep_pitch", "tube_selection",
        "tube_arms"]


def test_the_lean_worlds_stages_and_sweeps_follow_its_config():
    """(End to end: the quick study, tests/test_cli_autonomous.py.)"""
    config = LeanWorldConfig(per_roll=1, rolls=(0, 12), select=1, n_default=2, n_arm=1,
                             sweep_per_value=1, sweep_step_deg=20.0,
                             sweep_limits_deg=(20.0, 0.0))
    assert config.sweeps() == {"roll": (-20.0, 0.0, 20.0), "pitch": (0.0,)}
    stages = lean_world_stages(config)
    assert [s.name for s in stages] == ["lean_teleop", "lean_learn", "lean_sweep_roll",
                                        "lean_sweep_pitch", "lean_selection", "lean_arms"]
    assert [s.trials for s in stages] == [9 * 2, 0, 3, 1, len(DEFAULT_CANDIDATES),
                                          2 + (len(ARMS) - len(BOUND_ARMS) - 1)]
    bound = lean_world_stages(dataclasses.replace(config, bound_arms=True))
    assert bound[-1].trials == 2 + (len(ARMS) - 1)
    assert arm_names(bound_arms=False) == tuple(n for n in ARMS if n not in BOUND_ARMS)
    assert set(BOUND_ARMS) <= set(ARMS) and arm_names(bound_arms=True) == tuple(ARMS)
    default = lean_world_stages(LeanWorldConfig())
    assert default[2].trials == 17 * 3 and default[3].trials == 13 * 3


def test_the_help_and_the_docs_give_the_lean_worlds_and_the_studys_sizes(capsys):
    from pathlib import Path

    from isac_drake.apps.cli import main
    from isac_drake.studies.config import TUBE_WORLD, quick_config, quick_lean_config

    assert main(["lean-world", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    full = sum(s.trials for s in lean_world_stages(LeanWorldConfig()))
    quick = sum(s.trials for s in lean_world_stages(quick_lean_config()))
    assert f"{full} trials" in text and f"--quick: {quick}" in text
    bound = sum(s.trials for s in lean_world_stages(LeanWorldConfig(bound_arms=True)))
    assert f"{bound} with --bound-arms" in text
    root = Path(__file__).parents[1]
    report = " ".join((root / "docs" / "report.md").read_text().split())
    assert f"(default `isac_lean_world`, {full} trials; `--quick` {quick})" in report
    from isac_drake.studies.config import StudyConfig
    from isac_drake.studies.plan import study_plan

    study = sum(s.trials for s in study_plan(StudyConfig()))
    assert f"The whole study simulates {study} trials" in report
    names = [s.name for s in study_plan(StudyConfig())]
    for world in ("lean", "tube"):  # where each lean world runs in the main job
        first, last = names.index(f"{world}_teleop") + 1, names.index(f"{world}_arms") + 1
        assert f"stages {first}-{last} of isac-smc experiment" in text
        assert f"stages {first}-{last}" in report
    # the main job's own help: its size, --quick's and --bound-arms' (both lean worlds)
    assert main(["experiment", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    quick_study = sum(s.trials for s in study_plan(quick_config()))
    bound_study = sum(s.trials for s in study_plan(dataclasses.replace(
        StudyConfig(), lean_world=LeanWorldConfig(bound_arms=True),
        tube_world=LeanWorldConfig(bound_arms=True, layers=TUBE_WORLD))))
    assert f"{study} trials" in text and f"--quick: {quick_study}" in text
    assert f"{bound_study - study} trials more" in text
    assert f"| (none) | the whole study on built-in defaults | {study} |" in report
    assert f"the report says its rates are not the study's | {quick_study} |" in report
    assert f"in the pole's and in the tube's | +{bound_study - study} |" in report
    readme = " ".join((root / "README.md").read_text().split())
    assert f"The study's {study} trials" in readme


def test_lean_world_object_tube_runs_the_tube_world(tmp_path, monkeypatch, capsys):
    """`isac-smc lean-world --object tube`: the lean world's config over the
    tube's scenario layers; an unknown object is refused by argparse."""
    from isac_drake.apps import cli, commands_study
    from isac_drake.studies.config import TUBE_WORLD

    ran = []
    monkeypatch.setattr(commands_study, "_run_a_study",
                        lambda run, out, config, args: (ran.append(config), (None, 0))[1])
    assert cli.main(["lean-world", "--object", "tube", "--quick",
                     "--out", str(tmp_path / "t")]) == 0
    assert ran[0].layers == TUBE_WORLD and "the lean world: 60 trials" in capsys.readouterr().err
    assert cli.main(["lean-world", "--object", "crate", "--out", str(tmp_path / "c")]) == 2
    assert "invalid choice: 'crate'" in capsys.readouterr().err and len(ran) == 1


def test_the_ablation_learns_the_estimate_from_each_channel_group_alone(teaching_trials):
    """Each group of ABLATION: the estimate's out-of-fold R^2 per axis and
    the roll's RMS error, on the same trials and labels."""
    import numpy as np

    from isac_drake.smc.reflex.labels import measured_misalignment
    from isac_drake.studies.lean_world.arms import ABLATION, ablation

    labels = [measured_misalignment(t) for t in teaching_trials]
    out = ablation(teaching_trials, labels, "stop")
    assert list(out) == list(ABLATION)
    for group in out.values():
        assert set(group) == {"roll", "pitch", "yaw", "roll_rms_deg"}
        assert group["roll"] <= 1.0 and group["roll_rms_deg"] > 0.0
    rms = np.sqrt(np.mean(np.array(labels)[:, 0] ** 2))
    # the labels' own RMS about 0 bounds what an R^2 near 0 leaves (a loose, physical bound)
    assert min(g["roll_rms_deg"] for g in out.values()) < 2 * rms


def test_a_quick_lean_world_leaves_the_ablation_out_and_says_so():
    from isac_drake.studies.config import quick_lean_config
    from isac_drake.studies.lean_world.report import _ablation_lines

    assert not quick_lean_config().ablation and LeanWorldConfig().ablation
    assert "Not run" in _ablation_lines(None)[0]
