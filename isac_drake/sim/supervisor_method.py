"""What the scenario's `autonomy.method` asks of the supervisor: the one place
its struct's type is looked at (sim/configs.py DecideByEstimate,
DecideByS1Rule, DecideByClassifier).

    supervisor_arguments(method)  SmcSupervisor's method, correction and templates
    decides_by_estimate(method)   whether it needs the model's acceptance windows
    method_problems(method)       what is wrong with its settings, with the key's path

Light on purpose: the scenario's checks import it at every load, so it names
the classifiers rather than importing them (smc.classifiers.methods.METHODS,
scikit-learn's; a test holds the two names alike, and the structs' names to
the supervisor's).
"""

from __future__ import annotations

from isac_drake.sim.configs import DecideByClassifier, DecideByEstimate, DecideByS1Rule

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
