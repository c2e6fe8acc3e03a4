"""The generated reference pages (docs/scenario.md, cli.md, api.md) are what
the code generates, and every scenario key has a meaning and a unit."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest

from isac_drake.apps import reference

DOCS = Path(__file__).resolve().parents[1] / "docs"


@pytest.fixture(scope="module")
def pages():
    return reference.pages()


@pytest.mark.parametrize("name", reference.PAGES)
def test_each_page_is_current(pages, name):
    assert (DOCS / name).read_text() == pages[name], \
        f"docs/{name} is stale: run python scripts/write_docs.py"


def test_every_scenario_key_has_a_meaning_and_a_unit():
    assert reference.undocumented_keys() == []


def test_a_key_without_a_docstring_or_a_unit_is_found():
    @dataclass
    class Toy:
        speed_mps: float = 1.0
        """How fast."""
        count: int = 3
        """Without a unit bracket."""
        silent_s: float = 0.5

    assert reference.undocumented_keys(Toy) == ["count", "silent_s"]


def test_units_come_from_the_name_or_the_docstring():
    assert reference.unit_and_meaning("approach_speed_mps", "[lo, hi] Speed.") == (
        "m/s", "[lo, hi] Speed.")
    assert reference.unit_and_meaning("position", "[m] Where.") == ("m", "Where.")
    assert reference.unit_and_meaning("gain", "No unit.") == ("", "No unit.")


def test_the_scenario_page_lists_every_key_with_its_defaults(pages):
    text = pages["scenario.md"]
    keys = [k for k, *_ in reference.scenario_keys()]
    assert len(keys) > 90 and all(f"`{k}`" in text for k in keys)
    # the autonomous file's changes show in their own column
    assert "| `max_duration_s` | s | `15.0` | `25.0` |" in text


def test_the_cli_page_has_every_command_and_option(pages):
    from isac_drake.apps.cli import build_parser

    sub = reference._subparsers(build_parser())
    for name, command in sub.choices.items():
        assert f"## isac-smc {name}" in pages["cli.md"]
        for action in (a for a in command._actions if a.dest != "help"):
            for flag in action.option_strings:
                assert f"`{flag}" in pages["cli.md"], (name, flag)
    assert "default: the CPUs this process may run on" in pages["cli.md"]


def test_the_api_page_has_every_public_function(pages):
    import isac_drake

    for name in isac_drake.api.__all__:
        assert f"## isac.{name}" in pages["api.md"]
        assert getattr(isac_drake, name).__doc__
