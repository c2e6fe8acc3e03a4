"""The study shows where it is: one counter over its plan, the time left
from what it measured, and a resumed stage that measures nothing."""

from __future__ import annotations

import pytest

from isac_drake.studies.plan import study_plan
from isac_drake.studies.stage_costs import Stage
from isac_drake.studies.progress import StudyProgress


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


PLAN = [Stage("teleop", "teleoperation", 10, 10.0), Stage("evaluate", "evaluation", 0, 2.0),
        Stage("auto", "autonomous", 20, 30.0), Stage("report", "the report", 0, 1.0)]


def test_one_counter_over_the_plan_and_the_time_left_from_the_throughput():
    said, clock = [], Clock()
    stages = StudyProgress(PLAN, say=said.append, clock=clock)
    stages.begin("teleop")
    clock.t += 20.0  # 2 s per unit of cost
    stages.begin("evaluate")
    clock.t += 4.0
    stages.begin("auto")
    clock.t += 60.0
    stages.begin("report")
    stages.finish()
    assert said == ["[1/4] teleoperation", "[2/4] evaluation (about 66 s left)",
                    "[3/4] autonomous (about 62 s left)", "[4/4] the report (about 2 s left)"]
    assert stages.seconds == {"teleop": 20.0, "evaluate": 4.0, "auto": 60.0, "report": 0.0}


def test_a_resumed_stage_does_not_count_toward_the_throughput():
    said, clock = [], Clock()
    stages = StudyProgress(PLAN, say=said.append, clock=clock)
    stages.begin("teleop")
    stages.simulated(0)  # every trial was in its folder
    clock.t += 0.5
    stages.begin("evaluate")
    assert said[-1] == "[2/4] evaluation"  # nothing measured yet: no guess
    clock.t += 4.0
    stages.begin("auto")
    stages.simulated(10)  # half of its trials
    clock.t += 30.0
    stages.begin("report")
    # (4 s for 2 units + 30 s for 15 units) / 17 units = 2 s per unit
    assert said[-1] == "[4/4] the report (about 2 s left)"


def test_a_reused_stage_without_trials_does_not_count_toward_the_throughput():
    """A resume that reuses the model and the evaluation spends no time on
    them: counted, they made the rest look instant ("about 1 s left")."""
    said, clock = [], Clock()
    stages = StudyProgress(PLAN, say=said.append, clock=clock)
    stages.begin("teleop")
    stages.simulated(0)
    stages.begin("evaluate")
    stages.reused()
    clock.t += 0.1
    stages.begin("auto")
    assert said[-1] == "[3/4] autonomous"  # still nothing measured: no guess
    stages.simulated(20)
    clock.t += 60.0
    stages.begin("report")
    assert said[-1] == "[4/4] the report (about 2 s left)"  # 60 s for 30 units
    assert stages.resumed == {"teleop", "evaluate"}  # the report says which were found done


def test_the_default_plans_stages_have_distinct_names_and_end_with_the_report():
    from isac_drake.studies.config import StudyConfig, quick_config

    for config in (StudyConfig(), quick_config()):
        plan = study_plan(config)
        names = [s.name for s in plan]
        assert len(set(names)) == len(names) and names[-1] == "report"
        assert len({s.label for s in plan}) == len(plan)  # told apart in words too
    with pytest.raises(ValueError, match="distinct names"):
        StudyProgress([PLAN[0], PLAN[0]])


def test_the_plan_runs_the_tubes_lean_world_after_the_poles_under_names_of_its_own():
    """The pole's stages keep their names and labels (results and resumes
    name them); the tube's follow, "tube_" and "tube world: ..."; None
    leaves them out. The quick study's tube world still runs every stage."""
    import dataclasses

    from isac_drake.studies.config import StudyConfig, quick_config

    pole = ["lean_teleop", "lean_learn", "lean_sweep_roll", "lean_sweep_pitch",
            "lean_selection", "lean_arms"]
    tube = [n.replace("lean_", "tube_", 1) for n in pole]
    for config in (StudyConfig(), quick_config()):
        plan = study_plan(config)
        names = [s.name for s in plan]
        k = names.index("lean_teleop")
        assert names[k:k + 12] == pole + tube and names[k + 12] == "report"
        labels = [s.label for s in plan[k:k + 12]]
        assert all(x.startswith("lean world: ") for x in labels[:6])
        assert all(x.startswith("tube world: ") for x in labels[6:])
        without = study_plan(dataclasses.replace(config, tube_world=None))
        assert [s.name for s in without] == names[:k + 6] + ["report"]
    full = study_plan(StudyConfig())
    labels = {s.name: s.label for s in full}
    assert all(labels[t] == labels[p].replace("lean world: ", "tube world: ", 1)
               for p, t in zip(pole, tube))  # the same sizes by default
    assert sum(s.trials for s in full if s.name.startswith("tube_")) == 776
    assert sum(s.trials for s in full if not s.name.startswith("tube_")) == 1076
    quick = [s for s in study_plan(quick_config()) if s.name.startswith("tube_")]
    assert all(s.trials for s in quick if s.name != "tube_learn")  # every stage simulates
    assert sum(s.trials for s in quick) == 43


def test_an_unfinished_study_has_a_report_that_says_which_stages_ran():
    from isac_drake.studies.progress import progress_report

    pages, clock = [], Clock()
    stages = StudyProgress(PLAN, say=lambda m: None, clock=clock, on_change=pages.append)
    stages.begin("teleop")
    clock.t += 80.0
    stages.begin("evaluate")
    text = progress_report(stages, interrupted=True)
    assert text.startswith("# ISAC SMC study: not finished")
    assert "This study was interrupted" in text and "Run the same command again" in text
    assert "| 1 | teleoperation | 10 | done (80 s) |" in text
    assert "| 2 | evaluation | - | **interrupted** |" in text
    assert "| 3 | autonomous | 20 | not run yet |" in text
    assert "- teleop/ (its trial files and manifest.json)" in text
    assert "evaluation/report.md" not in text  # not finished: not pointed to
    assert len(pages) == 3  # teleop began; it ended and evaluate began
    assert "is running" in progress_report(stages)


def test_an_interrupted_study_leaves_a_report_and_resumes_without_learning_again(
        tmp_path, monkeypatch):
    """Ctrl-C in the first autonomous stage, then the same command again:
    the teleoperated dataset is unchanged, so the model and the evaluation
    are reused; a changed dataset is learned from again."""
    import isac_drake.studies.learning_cache as cache
    import isac_drake.studies.experiment.run as study
    from isac_drake.data.dataset import write_manifest
    from isac_drake.data.trial_file import save_trial
    from isac_drake.studies.config import quick_config
    from isac_drake.studies.context import StudyContext
    from synthetic_trials import make_trial

    from types import SimpleNamespace
    from isac_drake.data.trial import CATEGORIES
    from isac_drake.runs.summary import summarize

    calls = {"learn": 0, "evaluate": 0}
    model = SimpleNamespace(
        categories=(0, 10, -10), classifier_episode="approach", classifier_channels=("fx",),
        events={"grasp": SimpleNamespace(describe=lambda: "the grasp's event")},
        program=SimpleNamespace(approach_speed_mps=0.05, durations={"approach": 1.0}),
        windows=None, observable_axes=lambda: (False, False, False),
        reflex_problem="no window learned")

    def teleoperate(out, config, ctx):
        trials = [make_trial(c, r) for c in (0, 10, -10) for r in range(2)]
        for t in trials:
            if not (out / "teleop" / f"{t.trial_id}.h5").exists():
                save_trial(t, out / "teleop")
        write_manifest(out / "teleop")
        return trials, summarize(trials, categories=CATEGORIES)

    def learn(trials, out, **kw):
        calls["learn"] += 1
        (out / "smc_model.h5").write_bytes(b"a model")
        return model, out / "smc_model.h5"

    def evaluate(trials, folder, ev, **kw):
        calls["evaluate"] += 1
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "report.md").write_text("tables")
        return {"tables": {"lag0": {"S1": {"mean": 0.5}}}, "paper": {}}

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(study, "_teleoperate", teleoperate)
    monkeypatch.setattr(study, "_learn", learn)
    monkeypatch.setattr(study, "evaluate", evaluate)
    monkeypatch.setattr(study, "_autonomous", interrupted)
    monkeypatch.setattr(cache, "load_model", lambda path: model)
    out = tmp_path / "study"
    for _ in range(2):
        with pytest.raises(KeyboardInterrupt):
            study.run_study(out, quick_config(), StudyContext(progress=False, say=lambda m: None))
        report = (out / "report.md").read_text()
        assert "This study was interrupted" in report
        assert "| 2 | learning and the paper's evaluation (4 splits) | - | done" in report
        assert "| 3 | autonomous, without the reflex" in report and "**interrupted**" in report
        # the finished stages' sections, in full; the others say they have not run
        assert "## 1. Teleoperation" in report and "| +0 deg | 2 |" in report
        assert "| Table 2: cross-correlation, lag 0 | 50.0 % |" in report.split("## 2.")[1]
        assert "the grasp's event" in report
        auto = report.split("## 4. Autonomous operation, with and without the reflex")[1]
        assert auto.lstrip().startswith("Not run yet")
        tube = report.split("## 7. The leaning tube")[1]  # after the pole's, not run either
        assert tube.lstrip().startswith("Not run yet") and "## 6. The leaning pole" in report
    assert calls == {"learn": 1, "evaluate": 1}  # the second run reused them
    save_trial(make_trial(0, 7), out / "teleop")  # the dataset changed: learned again
    with pytest.raises(KeyboardInterrupt):
        study.run_study(out, quick_config(), StudyContext(progress=False, say=lambda m: None))
    assert calls == {"learn": 2, "evaluate": 2}
