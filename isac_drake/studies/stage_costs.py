"""A study's stage, and what its trials cost.

Autonomous trials cost more or less than a teleoperated one (they simulate
longer, and a corrected reach re-approaches): the factors below are the
per-trial wall times of a study's stages over that of a teleoperated trial,
measured with 2 processes. The fixed-pole runs and the lean world's: the
study of 2026-12-18 at commit 25bf0d5 (BENCHMARKS.md, "The whole study";
docs/benchmarks-history.md, "the whole study with the leaning pole"): 60 s, 94 s, 48 s and 53 s for the 70, 70, 35 and 35
fixed-pole trials; the lean's roll sweep 46 s for 51 trials (aim upright, no
reflex), its pitch sweep 69 s for 39 with the practice's learning (33 s);
the 620 arm trials 710 s (440 without a reflex at the sweep's rate, so 1.73 s
each for the 180 with one); against 68 s for 90 teleoperated trials
(`isac-smc teleop --layout fixed --trials-per-category 30 --jobs 2`, the same
day). The open world's and the reach errors' (with --commanded-errors): the
970-trial study of 2026-12-18 (126 teleoperated trials 94 s, 45 + 45
autonomous 65 s and 41 s; sweeps 169 s for 189, drawn 283 s for 200 and 94 s
for 100, against 63 s for 90 teleoperated trials). The lean world's jig
teaching is taken at the open world's teaching rate (the same kind of trial;
resumed in the run above, so not timed there). They are ratios, so a
machine's speed cancels; the estimate is as good as one calibration trial on
a machine whose load changes.
"""

from __future__ import annotations

from dataclasses import dataclass

COST_PER_TRIAL = {"teleop": 1.0, "no_reflex": 1.14, "reflex": 1.77, "reflex_category": 1.81,
                  "s1_rule": 2.01,
                  # the lean world's: aiming upright or by a fit without a reflex, with one
                  "lean_no_reflex": 1.20, "lean_reflex": 2.29,
                  # the open world's (poles in the region)
                  "open_teleop": 1.07, "open_reflex": 2.06, "open_no_reflex": 1.30,
                  # reach errors (open world): the sweeps' and the drawn runs'
                  "reach_reflex": 2.02, "reach_no_reflex": 1.31}
LEAN_LEARN_TRIALS = 11.0
"""The lean world's learning from the jig's trials, in teleoperated trials
(8.4 s at 0.76 s per trial)."""
PRACTICE_LEARN_TRIALS = 44.0
"""The practice's learning (the estimate fitted again on the teaching and the
sweeps), in teleoperated trials (33 s at 0.76 s per trial)."""


@dataclass(frozen=True)
class Stage:
    name: str
    label: str
    trials: int  # simulated trials (0: no simulation)
    cost: float  # in teleoperated trials
