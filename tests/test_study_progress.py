"""The study shows where it is: one counter over its plan, the time left
from what it measured, and a resumed stage that measures nothing."""

from __future__ import annotations

import pytest

from isac_drake.studies.study_plan import Stage, study_plan
from isac_drake.studies.study_progress import StudyProgress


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


def test_the_default_plans_stages_have_distinct_names_and_end_with_the_report():
    from isac_drake.studies.study_config import StudyConfig, quick_config

    for config in (StudyConfig(), quick_config()):
        plan = study_plan(config)
        names = [s.name for s in plan]
        assert len(set(names)) == len(names) and names[-1] == "report"
        assert len({s.label for s in plan}) == len(plan)  # told apart in words too
    with pytest.raises(ValueError, match="distinct names"):
        StudyProgress([PLAN[0], PLAN[0]])
