"""The README's front door and CI agree."""

from pathlib import Path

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
