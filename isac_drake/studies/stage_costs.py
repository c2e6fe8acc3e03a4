"""A study's stage, and what its trials cost.

Autonomous trials cost more or less than a teleoperated one (they simulate
longer, and a corrected reach re-approaches): the factors below are the
per-trial wall times of the stages of the default study over that of its
teleoperation stage, measured in BENCHMARKS.md ("the whole study, 970
trials", 2026-12-18, 2 processes: 63 s for 90 teleoperated trials; 105 s,
88 s and 62 s for the 70, 70 and 35 fixed-pole autonomous ones; 62 s for
learning and the evaluation's 50 splits x 5 signal sets; the open world's
126 teleoperated trials 94 s, its learning with each position left out
56 s, its 45 + 45 autonomous trials 65 s with the reflex and 41 s without;
the reach errors' 189 sweep trials 169 s, the 200 drawn with the reflex
283 s and the 100 without 94 s). They are ratios, so a machine's speed
cancels; the estimate is as good as one calibration trial on a machine
whose load changes.
"""

from __future__ import annotations

from dataclasses import dataclass

COST_PER_TRIAL = {"teleop": 1.0, "no_reflex": 2.14, "reflex": 1.80, "reflex_category": 2.53,
                  "s1_rule": 1.80,  # (not measured yet: the reflex's, one re-approach at most)
                  # the open world's (poles in the region)
                  "open_teleop": 1.07, "open_reflex": 2.06, "open_no_reflex": 1.30,
                  # reach errors (open world): the sweeps' and the drawn runs'
                  "reach_reflex": 2.02, "reach_no_reflex": 1.31}


@dataclass(frozen=True)
class Stage:
    name: str
    label: str
    trials: int  # simulated trials (0: no simulation)
    cost: float  # in teleoperated trials
