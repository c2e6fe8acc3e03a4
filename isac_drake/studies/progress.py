"""Where a running study is: one counter over its whole plan ([k/N], the
dry run's stages) and, at every stage, the time left, from the throughput
measured so far (wall seconds per unit of the plan's cost: the stages'
costs are in teleoperated trials, plan.COST_PER_TRIAL)."""

from __future__ import annotations

import time

from isac_drake.studies.stage_costs import Stage
from isac_drake.studies.wording import minutes


class StudyProgress:
    """`begin(name)` ends the stage running (timing it) and announces the
    plan's stage `name` as "[k/N] its label (about T left)"; `finish()`
    ends the last. `say` prints."""

    def __init__(self, plan: list[Stage], *, say=print, clock=time.perf_counter,
                 on_change=None):
        self._plan = list(plan)
        self._index = {s.name: k for k, s in enumerate(self._plan)}
        if len(self._index) != len(self._plan):
            raise ValueError("the plan's stages need distinct names")
        self._say, self._clock = say, clock
        self._cost_done = self._seconds_done = 0.0
        self._running: tuple[Stage, float] | None = None
        self._simulated: int | None = None
        self._on_change = on_change  # called with self whenever a stage begins or ends
        self.seconds: dict[str, float] = {}
        self.resumed: set[str] = set()  # stages that found (some of) their work done

    @property
    def plan(self) -> list[Stage]:
        return list(self._plan)

    @property
    def running(self) -> str | None:
        return None if self._running is None else self._running[0].name

    def status_markdown(self, *, interrupted: bool = False) -> list[str]:
        """The plan as a markdown table: each stage done (and its wall time),
        running (or interrupted) or not run yet."""
        lines = ["| | stage | trials | status |", "|---|---|---|---|"]
        for k, s in enumerate(self._plan):
            if s.name in self.seconds:
                status = f"done ({minutes(self.seconds[s.name])})"
            elif s.name == self.running:
                status = "**interrupted**" if interrupted else "**running**"
            else:
                status = "not run yet"
            lines.append(f"| {k + 1} | {s.label} | {s.trials or '-'} | {status} |")
        return lines

    def left_s(self, name: str) -> float | None:
        """Seconds left from the start of stage `name` on, at the throughput
        measured so far (None before any stage with a cost has finished)."""
        if self._cost_done <= 0:
            return None
        rest = sum(s.cost for s in self._plan[self._index[name]:])
        return rest * self._seconds_done / self._cost_done

    def begin(self, name: str) -> None:
        self.finish()
        k = self._index[name]
        left = self.left_s(name)
        eta = "" if left is None else f" (about {minutes(left)} left)"
        self._say(f"[{k + 1}/{len(self._plan)}] {self._plan[k].label}{eta}")
        self._running = (self._plan[k], self._clock())
        if self._on_change is not None:
            self._on_change(self)

    def reused(self) -> None:
        """The running stage reused what an earlier run made (its time says
        nothing of the throughput)."""
        self._simulated = 0

    def simulated(self, n: int) -> None:
        """How many trials the running stage simulated (fewer than planned on
        a resume: the rest were in their folder). Only what was simulated
        counts toward the measured throughput."""
        self._simulated = (self._simulated or 0) + int(n)

    def finish(self) -> None:
        if self._running is None:
            return
        stage, t0 = self._running
        elapsed = self._clock() - t0
        self.seconds[stage.name] = round(elapsed, 1)
        share = 1.0
        if self._simulated is not None:  # a stage with no trials: 0 if it was reused
            share = min(1.0, self._simulated / stage.trials) if stage.trials else 0.0
        if share < 1.0:
            self.resumed.add(stage.name)
        if share > 0:
            self._cost_done += share * stage.cost
            self._seconds_done += elapsed
        self._running, self._simulated = None, None
        if self._on_change is not None:
            self._on_change(self)


# Where each part of a study writes what it found (relative to its folder).
STAGE_FOLDERS = (("teleop", "teleop/ (its trial files and manifest.json)"),
                 ("evaluate", "evaluation/report.md (Tables 2-6, Figures 6-7)"),
                 ("auto_", "autonomous/<run>/ (trial files and manifest.json)"),
                 ("lean_", "lean_world/ (its report.md when its last stage ends)"),
                 ("tube_", "tube_world/ (its report.md when its last stage ends)"),
                 ("open_", "open_world/"), ("reach_", "reach_errors/"))


def progress_report(stages: StudyProgress, *, interrupted: bool = False,
                    sections: list[str] = ()) -> str:
    """report.md of a study that has not finished: its stages, which ran,
    where the finished ones' results are, then `sections` (the report's
    sections so far)."""
    done = set(stages.seconds)
    where = [f"- {text}" for prefix, text in STAGE_FOLDERS
             if any(name.startswith(prefix) for name in done)]
    head = ("was interrupted" if interrupted else "is running")
    return "\n".join([
        "# ISAC SMC study: not finished", "",
        f"This study {head}: the full report (targets, tables, figures) replaces this page "
        f"when its last stage ends. Run the same command again to resume: finished trials "
        f"are kept.", "",
        *stages.status_markdown(interrupted=interrupted), "",
        *(["The finished stages' results so far:", "", *where] if where
          else ["No stage has finished yet."]), *sections, ""])


class NoProgress:
    """For a stage run on its own: announces nothing."""

    def begin(self, name: str) -> None:
        pass

    def reused(self) -> None:
        pass

    def simulated(self, n: int) -> None:
        pass

    def finish(self) -> None:
        pass
