"""The scenario's loader: the config structs of sim/configs.py, read from
YAML by yaml_load_typed.

Unknown keys are refused (typo checking for free); every field has a
default, so a YAML file names only what it changes. Files are layered as
Drake layers configs (yaml_load_typed's `defaults`): the built-in
`diagrams/teleop_trial.yaml` (shipped as package data too) over the
dataclass defaults, then an autonomous run's `autonomous_reflex.yaml` over
it, then a user's file over the built-in file(s) of the command that
loads it (`load_scenario`).
"""


import copy
import dataclasses as dc
import types
import typing
from pathlib import Path

import numpy as np
import yaml

from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from isac_drake.errors import IsacError
from isac_drake.sim.configs import Scenario
from isac_drake.sim.scenario.checks import scenario_problems
from isac_drake.sim.scenario.older_files import (
    OlderScenarioError, choices_from_words, method_from_words, object_from_pole)
from isac_drake.sim.scenario.tagged_yaml import Tagged, scenario_data, tagged_text


class ScenarioError(IsacError, ValueError):
    """A scenario file that cannot be used; the message says why."""


def teaching_positions(scenario: Scenario) -> list[tuple[float, float]]:
    """The object positions [x, y] the operator teaches at: the cell centres
    of teaching.grid over the object's region (layout "grid"), or
    object.position (layout "fixed")."""
    t = scenario.teaching
    if t.layout == "fixed":
        return [(float(scenario.object.position[0]), float(scenario.object.position[1]))]
    (x_lo, x_hi), (y_lo, y_hi) = scenario.object.region.bounds()
    rows, cols = (int(n) for n in t.grid)
    xs = x_lo + (x_hi - x_lo) * (np.arange(rows) + 0.5) / rows
    ys = y_lo + (y_hi - y_lo) * (np.arange(cols) + 0.5) / cols
    return [(float(x), float(y)) for x in xs for y in ys]


def scenario_at(scenario: Scenario, pole_xy) -> Scenario:
    """A copy of `scenario` with the object standing at pole_xy [x, y]."""
    out = copy.deepcopy(scenario)
    out.object.position = [float(pole_xy[0]), float(pole_xy[1]), float(scenario.object.position[2])]
    return out


def scenario_leaning(scenario: Scenario, lean_deg) -> Scenario:
    """A copy of `scenario` with the object leaning by lean_deg [roll, pitch]."""
    out = copy.deepcopy(scenario)
    out.object.lean_deg = [float(lean_deg[0]), float(lean_deg[1])]
    return out


TELEOP_SCENARIO = "teleop_trial.yaml"
AUTONOMOUS_SCENARIO = "autonomous_reflex.yaml"


def default_scenario_path(name: str = TELEOP_SCENARIO) -> Path:
    here = Path(__file__).resolve().parents[2]  # the isac_drake package
    for candidate in (here / "diagrams", here.parent / "diagrams"):
        if (candidate / name).is_file():
            return candidate / name
    raise FileNotFoundError(f"diagrams/{name} is missing from the installation")


def load_scenario(path: "str | Path | None" = None, default: str = TELEOP_SCENARIO) -> Scenario:
    """Loads a scenario in layers, as Drake layers configs: the built-in
    teleop_trial.yaml (it names every default), then the built-in `default`
    of diagrams/ over it (autonomous_reflex.yaml for an autonomous run),
    then your file at `path` (None: none) over those. Each file over
    another names only what it changes."""
    scenario = _load_file(default_scenario_path(TELEOP_SCENARIO), defaults=Scenario())
    if default != TELEOP_SCENARIO:
        scenario = _load_file(default_scenario_path(default), defaults=scenario)
    if path is not None:
        scenario = _load_file(Path(path), defaults=scenario)
    return scenario


def _load_file(path: Path, *, defaults: Scenario) -> Scenario:
    try:
        text = path.read_text()
    except OSError as e:
        raise ScenarioError(f"cannot read scenario {path}: {e.strerror or e}") from None
    return scenario_from_yaml(text, origin=str(path), defaults=defaults)


def scenario_from_yaml(text: str, origin: str = "<text>", *,
                       defaults: Scenario | None = None) -> Scenario:
    """The scenario of a YAML text over `defaults` (None: Scenario())."""
    try:
        data = scenario_data(text)
    except yaml.YAMLError as e:
        raise ScenarioError(f"scenario {origin} is not valid YAML: {e}") from None
    if data is not None and not isinstance(data, dict):
        raise ScenarioError(f"scenario {origin}: expected a mapping of keys, not {type(data).__name__}")
    if data:
        try:
            older = method_from_words(choices_from_words(object_from_pole(data)))
        except OlderScenarioError as e:
            raise ScenarioError(f"scenario {origin}: {e}") from None
        if older != data:
            text, data = tagged_text(older), older
    _check_keys(data or {}, Scenario, "", origin=origin)
    try:
        scenario = yaml_load_typed(schema=Scenario, data=text,
                                   defaults=defaults if defaults is not None else Scenario())
    except (RuntimeError, ValueError, TypeError) as e:  # pydrake's loader: a value of the wrong type
        raise ScenarioError(f"scenario {origin}: {e}") from None
    _validate(scenario, origin)
    return scenario


def _fields(schema) -> "dict | None":
    """name -> type of a dataclass's or a Drake config struct's fields
    (None: neither)."""
    if dc.is_dataclass(schema):
        return {f.name: f.type for f in dc.fields(schema)}
    drake_fields = getattr(schema, "__fields__", None)  # e.g. SimulatorConfig
    return None if drake_fields is None else {f.name: f.type for f in drake_fields}


def _choices(schema) -> "dict | None":
    """tag -> struct of a Union of config structs (a typed choice), or None."""
    members = typing.get_args(schema) if typing.get_origin(schema) in (
        typing.Union, types.UnionType) else ()
    return {m.__name__: m for m in members} or None


def _chosen(value, schema, path: str, *, origin: str):
    """The struct a typed choice's YAML value selects (the schema itself when
    it is no choice). Untagged, the first: as Drake's yaml_dump_typed writes
    the first alternative of a variant without its tag."""
    choices = _choices(schema)
    if choices is None:
        if isinstance(value, Tagged):
            raise ScenarioError(
                f"scenario {origin}: '{path}' is '!{value.tag}'; it takes one struct, "
                f"{getattr(schema, '__name__', schema)}: write it without a tag")
        return schema
    if not isinstance(value, Tagged):
        return next(iter(choices.values()))
    if value.tag not in choices:
        raise ScenarioError(
            f"scenario {origin}: '{path}' is '!{value.tag}'; choose one of "
            + ", ".join(f"!{name}" for name in choices))
    return choices[value.tag]


def _check_keys(data: dict, schema, path: str, *, origin: str) -> None:
    """Names an unknown key, or an unknown choice's tag, with its full path
    (Drake's loader names only the key)."""
    fields = _fields(schema)
    for key, value in data.items():
        if key not in fields:
            hint = ("; a turn is for an object with a symmetry of its own, as !Tube "
                    "(the pole looks the same at every turn)"
                    if key == "turn_deg" and path == "object." else "")
            raise ScenarioError(
                f"scenario {origin}: unknown key '{path}{key}'; known keys here: "
                f"{', '.join(fields) or '(none)'}{hint}")
        if not isinstance(value, dict):
            continue
        chosen = _chosen(value, fields[key], f"{path}{key}", origin=origin)
        if _fields(chosen) is not None:
            _check_keys(value, chosen, f"{path}{key}.", origin=origin)


def scenario_to_yaml(scenario: Scenario) -> str:
    return yaml_dump_typed(scenario)


def _validate(s: Scenario, origin: str) -> None:
    problems = scenario_problems(s)
    if problems:
        raise ScenarioError(f"scenario {origin}: " + "; ".join(problems))
