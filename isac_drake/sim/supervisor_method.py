"""The scenario's `autonomy.method` (its choices DecideByEstimate,
DecideByS1Rule, DecideByClassifier, which sim/configs.py's AutonomyConfig
holds) and what it asks of the supervisor: the one place its struct's type
is looked at.

    supervisor_arguments(method)  SmcSupervisor's method, correction and templates
    decides_by_estimate(method)   whether it needs the model's acceptance windows
    method_problems(method)       what is wrong with its settings, with the key's path

Light on purpose: the scenario's checks import it at every load, so it names
the classifiers rather than importing them (smc.classifiers.methods.METHODS,
scikit-learn's; a test holds the two names alike, and the structs' names to
the supervisor's).
"""

# No `from __future__ import annotations`: Drake's YAML loader reads the
# structs' field types as types, not strings.
from dataclasses import dataclass


@dataclass
class DecideByEstimate:
    """The supervisor decides by the misalignment estimate: its 90 % interval on
    every axis, fused over the trial's approaches, against the acceptance windows
    learned from the teaching outcomes (smc/reflex/). The default."""

    name = "estimate"  # what a study records (its method)


@dataclass
class DecideByS1Rule:
    """The supervisor corrects by minus S1's own orientation relative to the pole
    taken as upright (smc/reflex/s1_rule.py): no learning, the comparison at a
    pole whose misalignment the robot commanded itself."""

    name = "s1_rule"


@dataclass
class DecideByClassifier:
    """The supervisor decides by one of the paper's classifiers; a verdict whose
    best score is below autonomy.min_score is low-confidence."""

    name: str = "lag0"
    """[text] The classifier: lag0, maxlag, corr_less_auto, svd or mlp (the model's)."""
    correction: str = "category"
    """[text] "category" rolls a confident misaligned verdict back by its category, a
    low-confidence one not at all; "estimate" rolls every verdict but a confident
    "aligned" back by the model's roll estimate and checks again."""
    templates: str = "pooled"
    """[text] lag0's characteristic signals: "pooled" over the teaching positions or
    "blended" from the 3 nearest to the fixation target
    (smc/classifiers/local_templates.py)."""


CLASSIFIERS = ("lag0", "maxlag", "corr_less_auto", "svd", "mlp")
CORRECTIONS = ("category", "estimate")
TEMPLATES = ("pooled", "blended")
KEY = "autonomy.method"


def supervisor_arguments(method) -> dict:
    """SmcSupervisor's keyword arguments `method`, `correction` and
    `templates` for autonomy.method. Only a classifier has a correction and
    templates of its own; the estimate and the S1 rule record lag0's pooled
    scores beside their verdict."""
    if isinstance(method, DecideByClassifier):
        return {"method": method.name, "correction": method.correction,
                "templates": method.templates}
    if isinstance(method, (DecideByEstimate, DecideByS1Rule)):
        return {"method": method.name, "correction": "category", "templates": "pooled"}
    raise TypeError(f"{KEY} is a {type(method).__name__}; it takes !DecideByEstimate, "
                    f"!DecideByS1Rule or !DecideByClassifier")


def decides_by_estimate(method) -> bool:
    """Whether autonomy.method decides by the estimate against the acceptance
    windows (the model must have them)."""
    return isinstance(method, DecideByEstimate)


def method_problems(method) -> list[str]:
    """What is wrong with autonomy.method's settings, one sentence each with
    the key's path; [] if nothing."""
    if not isinstance(method, DecideByClassifier):
        return []
    problems = []
    if method.name not in CLASSIFIERS:
        problems.append(f"{KEY}.name must be one of {', '.join(CLASSIFIERS)}, "
                        f"not {method.name!r}")
    if method.correction not in CORRECTIONS:
        problems.append(f"{KEY}.correction must be 'category' or 'estimate', "
                        f"not {method.correction!r}")
    if method.templates not in TEMPLATES:
        problems.append(f"{KEY}.templates must be 'pooled' or 'blended', "
                        f"not {method.templates!r}")
    return problems
