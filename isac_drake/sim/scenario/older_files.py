"""What a scenario written before today's keys reads as.

Trial files keep the scenario they ran (`scenario_text`), so a file from
before a key changed must still load, as what it meant:

- `pole:` is the object, `object:` (before the object was a directive);
- `perception: camera | scene`, `servo: visual | open_loop` and
  `autonomy: {aim: upright | camera_lean | oracle}` are the typed choices
  (!CameraPerception, !VisualServo, !AimUpright, ...); the visual servo's
  settings under `visual_servo:` are the !VisualServo's own, and
  `operator.pole_estimate_std_m` the !ScenePerception's;
- `autonomy: {method: estimate | s1_rule | lag0 | ...}` is the method's
  choice (!DecideByEstimate, !DecideByS1Rule, !DecideByClassifier {name}),
  and `autonomy.correction`, `autonomy.templates` the classifier's own.

Each function takes the scenario's plain data (tagged_yaml.scenario_data)
and gives it converted, or raises OlderScenarioError saying how to convert
it by hand.
"""

from __future__ import annotations

from isac_drake.sim.scenario.tagged_yaml import Tagged
from isac_drake.sim.supervisor_method import CLASSIFIERS

WORDS = {  # key (its path) -> the word a file named a choice by -> the choice's tag
    "perception": {"camera": "CameraPerception", "scene": "ScenePerception"},
    "servo": {"visual": "VisualServo", "open_loop": "OpenLoopServo"},
    "autonomy.aim": {"upright": "AimUpright", "camera_lean": "AimCameraLean",
                     "oracle": "AimOracle"},
}

METHOD_WORDS = {"estimate": "DecideByEstimate", "s1_rule": "DecideByS1Rule"}  # and CLASSIFIERS
# A classifier's settings beside autonomy.method in an older file, with what they
# defaulted to there: an older file that named a classifier alone meant these.
CLASSIFIER_SETTINGS = {"correction": "estimate", "templates": "pooled"}


class OlderScenarioError(ValueError):
    """An older scenario's key that cannot be converted; the message says how."""


def object_from_pole(data: dict) -> dict:
    """`pole:` read as `object:`, the same keys under it."""
    if "pole" not in data:
        return data
    if "object" in data:
        raise OlderScenarioError("both 'pole' and 'object'; 'pole' is the older name of "
                                 "'object': keep one")
    data = dict(data)
    data["object"] = data.pop("pole")
    return data


def choices_from_words(data: dict) -> dict:
    """The choices a file named by a word, as tags; `visual_servo:` into the
    visual servo's own settings (the servo the file chose, else the
    default, !VisualServo); `operator.pole_estimate_std_m` into the scene
    perception's (dropped with the camera's, which measures its own)."""
    words = {path: _at(data, path) for path in WORDS if isinstance(_at(data, path), str)}
    if not words and "visual_servo" not in data and _at(
            data, "operator.pole_estimate_std_m") is None:
        return data
    data = {k: dict(v) if isinstance(v, dict) and not isinstance(v, Tagged) else v
            for k, v in data.items()}
    for path, word in words.items():
        tag = WORDS[path].get(word)
        if tag is None:
            raise OlderScenarioError(
                f"{path} '{word}' is no choice: write {path.rpartition('.')[2]}: "
                + " or ".join(f"!{t} {{}}" for t in WORDS[path].values()))
        *parents, last = path.split(".")
        where = data
        for key in parents:
            where = where[key]
        where[last] = Tagged(tag, {})
    settings = data.pop("visual_servo", None)
    if settings is not None:
        servo = data.get("servo", Tagged("VisualServo", {}))
        if not isinstance(servo, Tagged) or servo.tag == "VisualServo":
            data["servo"] = Tagged("VisualServo", {**settings, **servo})
    operator = data.get("operator")
    if isinstance(operator, dict) and "pole_estimate_std_m" in operator:
        operator = data["operator"] = dict(operator)
        std = operator.pop("pole_estimate_std_m")
        perception = data.get("perception")
        if isinstance(perception, Tagged) and perception.tag == "ScenePerception":
            data["perception"] = Tagged("ScenePerception", {"estimate_std_m": std, **perception})
    return data


def method_from_words(data: dict) -> dict:
    """`autonomy.method` named by a word as its choice; a classifier's
    `autonomy.correction` and `autonomy.templates` inside it (the older
    defaults, CLASSIFIER_SETTINGS, where the file names none). Beside
    another method, or with none (the built-in files decided by the
    estimate), the two are dropped: they did nothing."""
    autonomy = data.get("autonomy")
    if not isinstance(autonomy, dict) or isinstance(autonomy, Tagged):
        return data
    method = autonomy.get("method")
    settings = {k: autonomy[k] for k in CLASSIFIER_SETTINGS if k in autonomy}
    if not isinstance(method, str) and not settings:
        return data
    if isinstance(method, dict):
        raise OlderScenarioError(
            f"autonomy.{' and autonomy.'.join(settings)} beside a method's tag: a classifier's "
            f"settings go inside it, method: !DecideByClassifier {{name: lag0, "
            + ", ".join(f"{k}: {v}" for k, v in settings.items()) + "}")
    autonomy = {k: v for k, v in autonomy.items() if k not in CLASSIFIER_SETTINGS}
    if isinstance(method, str):
        autonomy["method"] = _method_choice(method, settings)
    return {**data, "autonomy": autonomy}


def _method_choice(word: str, settings: dict) -> Tagged:
    """The choice an older autonomy.method's word names, a classifier's
    settings inside it."""
    if word in CLASSIFIERS:
        return Tagged("DecideByClassifier", {"name": word, **CLASSIFIER_SETTINGS, **settings})
    if word in METHOD_WORDS:
        return Tagged(METHOD_WORDS[word], {})
    raise OlderScenarioError(
        f"autonomy.method '{word}' is no choice: write method: !DecideByEstimate {{}}, "
        f"!DecideByS1Rule {{}} or !DecideByClassifier {{name: {' | '.join(CLASSIFIERS)}}}")


def _at(data: dict, path: str):
    """The value at a dotted key path, None where it is missing."""
    for key in path.split("."):
        if not isinstance(data, dict) or key not in data:
            return None
        data = data[key]
    return data
