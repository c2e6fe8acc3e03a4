"""The README's front door and CI agree."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _commands(text):
    """The set-up command lines: those that make the venv."""
    return [line.strip() for line in text.splitlines()
            if "python3 -m venv .venv" in line and not line.lstrip().startswith("#")]


def test_ci_runs_the_readme_test_command():
    readme = _commands((ROOT / "README.md").read_text())
    ci = _commands((ROOT / ".ci" / "run").read_text())
    assert len(readme) == 2, "the README's set-up is two commands"
    assert ci == [readme[1]], "'.ci/run' must run exactly the README's test command"


def test_readme_main_command_uses_the_cli():
    install_and_run = _commands((ROOT / "README.md").read_text())[0]
    assert "pip install ." in install_and_run and "isac-smc experiment" in install_and_run


README = ROOT / "README.md"


def python_example() -> str:
    """The README's Python example: its one ```python block."""
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert len(blocks) == 1, "the README has one Python example"
    return blocks[0]


def test_the_readme_is_a_front_door():
    text = README.read_text()
    assert len(text.splitlines()) <= 150, "the README is read in five minutes"
    assert "../shared" not in text
    assert len(python_example().strip().splitlines()) <= 15


def test_every_link_of_the_readme_and_the_docs_resolves():
    """Relative links (and images) point at files of this repository."""
    pages = [README, ROOT / "BENCHMARKS.md", *sorted((ROOT / "docs").glob("*.md"))]
    broken = []
    for page in pages:
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text()):
            if "://" in target or target.startswith("mailto:"):
                continue
            if not (page.parent / target).exists():
                broken.append(f"{page.relative_to(ROOT)}: {target}")
    assert broken == []


def test_the_license_and_the_citation_agree():
    import tomllib

    import yaml

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == "BSD-3-Clause"
    assert (ROOT / "LICENSE").read_text().startswith("BSD 3-Clause License")
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["license"] == "BSD-3-Clause"
    assert cff["version"] == project["version"]
    paper = cff["references"][0]
    assert paper["year"] == 2001 and "teleoperation" in paper["title"]
    assert [a["family-names"] for a in paper["authors"]] == ["Cambron", "Peters"]


@pytest.mark.e2e
def test_the_readme_python_example_runs_as_written(tmp_path, monkeypatch, capsys):
    """The very block of the README, in a fresh folder: it teaches, learns
    and runs the paper's reflex, and prints a line per autonomous trial."""
    monkeypatch.chdir(tmp_path)
    exec(compile(python_example(), "README.md", "exec"), {"__name__": "readme"})
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 3 and all(line.startswith("auto000") for line in lines)
    assert all(("True" in line) != ("False" in line) for line in lines)
    import isac_drake as isac

    assert len(isac.load_dataset(tmp_path / "demo" / "teleop")) == 15
    assert isac.load_model(tmp_path / "demo" / "smc.h5").categories == (-10, 0, 10)
