"""The architecture, enforced: folders are layers and imports run one way.

    data <- smc;  data <- sim <- runs <- studies <- api <- apps

`isac_drake.errors` (and the package itself, for `__version__`) sit below
every layer; the package re-exports the public API (`isac_drake.api`) and
imports nothing else of its own. `data` and `smc` never import pydrake (a dataset loads and a
model learns on a machine without Drake); nothing imports `apps`; and no
module reaches itself through its imports (no cycle), lazy imports inside
functions included. Read from the source with `ast`, nothing is imported.

Inside a layer, each concept's subpackage imports from its own layer only
what `SUBPACKAGES` lists (the layer's top-level modules where it says TOP):
the layer's top builds on its subpackages, never the other way round.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "isac_drake"
BASE = {"isac_drake", "isac_drake.errors"}
ALLOWED = {  # layer -> the layers it may import
    "data": {"data"},
    "smc": {"data", "smc"},
    "sim": {"data", "smc", "sim"},
    "runs": {"data", "smc", "sim", "runs"},
    "studies": {"data", "smc", "sim", "runs", "studies"},
    "api": {"data", "smc", "sim", "runs", "studies", "api"},
    "apps": {"data", "smc", "sim", "runs", "studies", "api", "apps"},
}
PACKAGE_REEXPORTS = {"isac_drake.api"}  # what the package itself imports
NO_DRAKE = {"data", "smc"}
TOP = "the layer's top-level modules"
SUBPACKAGES = {  # subpackage -> what of its own layer it may import besides itself
    "data.lerobot_export": {TOP},
    "sim.sensors": set(),
    "sim.vision": {TOP},
    "sim.objects": {TOP, "sim.vision"},
    "sim.scenario": {TOP, "sim.objects", "sim.sensors", "sim.vision"},
    "sim.sources": {TOP, "sim.sensors", "sim.vision"},
    "sim.recording": {TOP, "sim.sensors", "sim.sources", "sim.vision", "sim.objects"},
    "smc.signals": set(),
    "smc.classifiers": {"smc.signals", "smc.intervals"},
    "smc.reflex": {"smc.signals"},
    "studies.paper_tables": {TOP},
    "studies.open_world": {TOP},
    "studies.reach_errors": {TOP},
    "studies.lean_world": {TOP},
    "studies.experiment": {TOP, "studies.paper_tables", "studies.open_world",
                           "studies.reach_errors", "studies.lean_world"},
}


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path, name: str | None = None) -> set[str]:
    """Every module `path` (module `name`) imports, anywhere in it, as
    absolute names."""
    name = name or module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            found.add(base)
            # `from isac_drake.x import y` may name a module y
            found.update(f"{base}.{alias.name}" for alias in node.names)
    return found


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}
GRAPH = {m: {i for i in imports(p) if i in MODULES} for m, p in MODULES.items()}


def layer(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in ALLOWED else None


def test_every_module_is_in_a_layer():
    strays = [m for m in MODULES if m not in BASE and layer(m) is None]
    assert strays == [], f"modules outside the layers {sorted(ALLOWED)}: {strays}"


def subpackage(module: str) -> str | None:
    """The concept's folder `module` lies in ("sim.vision"), None at a layer's top."""
    parts = module.split(".")
    return ".".join(parts[1:3]) if len(parts) > 3 or (
        len(parts) == 3 and ".".join(parts[1:3]) in SUBPACKAGES) else None


def inside_the_layer(module: str, target: str) -> bool:
    """May `module` import `target` of its own layer?"""
    own = subpackage(module)
    if own is None:
        return True  # a layer's top builds on all of it (no cycle: test_no_import_cycle)
    allowed = SUBPACKAGES.get(own, set()) | {own}
    theirs = subpackage(target)
    short = target.split(".", 1)[1]
    return (theirs is None and TOP in allowed) or any(
        short == a or short.startswith(a + ".") for a in allowed)


def violations(module: str, imported: set[str]) -> list[str]:
    """What `module` must not import of `imported`, with the reason."""
    own = layer(module)
    found = []
    for target in sorted(imported):
        if target.split(".")[0] in ("pydrake", "drake") and own in NO_DRAKE:
            found.append(f"{module} imports {target}; the {own} layer never imports pydrake")
        elif module == "isac_drake" and target in PACKAGE_REEXPORTS:
            continue
        elif target in MODULES and target not in BASE and (
                own is None or layer(target) not in ALLOWED[own]):
            found.append(f"{module} ({own}) imports {target} ({layer(target)})")
        elif target in MODULES and layer(target) == own and target.count(".") > 1 and (
                not inside_the_layer(module, target)):
            found.append(f"{module} ({subpackage(module)}) imports {target}, against the "
                         f"order of {own}'s subpackages (SUBPACKAGES)")
    return found


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_run_one_way(module):
    assert violations(module, imports(MODULES[module])) == []


def test_every_subpackage_has_its_rule():
    """A new concept's folder says what it may import before it lands."""
    found = {".".join(p.parent.relative_to(PACKAGE).parts) for p in PACKAGE.rglob("__init__.py")}
    nested = {f for f in found if f.count(".") == 1}
    assert nested == set(SUBPACKAGES), f"SUBPACKAGES lacks or names in vain: " \
        f"{sorted(nested ^ set(SUBPACKAGES))}"


def test_the_check_sees_imports_against_the_subpackages(tmp_path):
    """Inside a layer: a classifier importing the reflex, a sensor importing
    vision, a study importing another, and a subpackage importing the
    layer's top where it may not, are all found; the layer's top is free."""
    bad = tmp_path / "bad.py"
    bad.write_text("from isac_drake.smc.reflex.estimator import AXES\n"
                   "from isac_drake.smc.model import learn\n"
                   "from isac_drake.smc.signals.episodes import episodes\n")
    name = "isac_drake.smc.classifiers.bad"
    found = violations(name, imports(bad, name))
    assert len(found) == 2 and all("SUBPACKAGES" in f for f in found), found
    assert any("smc.reflex.estimator" in f for f in found)
    assert any("smc.model" in f for f in found)
    assert violations("isac_drake.smc.bad", imports(bad, "isac_drake.smc.bad")) == []
    bad.write_text("from isac_drake.sim.vision.head import add_head\n"
                   "from isac_drake.sim.robot import HAND\n")
    assert len(violations("isac_drake.sim.sensors.bad",
                          imports(bad, "isac_drake.sim.sensors.bad"))) == 2
    name = "isac_drake.sim.sources.bad"
    assert violations(name, imports(bad, name)) == []
    bad.write_text("from isac_drake.studies.open_world.run import run_open_world\n")
    assert len(violations("isac_drake.studies.reach_errors.bad",
                          imports(bad, "isac_drake.studies.reach_errors.bad"))) == 1
    assert violations("isac_drake.studies.experiment.bad",
                      imports(bad, "isac_drake.studies.experiment.bad")) == []


def test_base_modules_import_nothing_of_the_package():
    assert GRAPH["isac_drake.errors"] <= {"isac_drake"}, GRAPH["isac_drake.errors"]
    assert GRAPH["isac_drake"] <= PACKAGE_REEXPORTS, GRAPH["isac_drake"]


def test_the_package_imports_neither_drake_nor_the_learning_core():
    """`import isac_drake` (and so any `isac_drake.data` import) stays cheap
    and runs without Drake: the API imports inside its functions."""
    import subprocess
    import sys

    code = ("import sys, isac_drake, isac_drake.data.dataset; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('pydrake', 'sklearn', 'scipy') or m.startswith('isac_drake.smc')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]", out


def test_no_import_cycle():
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        path.append(m)
        # the package's own `__version__` is set before it imports the API
        for n in sorted(GRAPH[m] - {m, "isac_drake"}):
            if state.get(n) == 1:
                cycle = path[path.index(n):] + [n]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if n not in state:
                visit(n)
        path.pop()
        state[m] = 2

    for m in sorted(MODULES):
        if m not in state:
            visit(m)


def test_the_check_sees_violations(tmp_path):
    """The checker itself: lazy and relative imports against the layers,
    and pydrake in the learning core, are all found."""
    bad = tmp_path / "bad.py"
    bad.write_text("import numpy\n"
                   "def f():\n"
                   "    from isac_drake.sim.robot import HAND\n"
                   "    from ..apps import cli\n"
                   "    import pydrake.systems.framework\n")
    found = violations("isac_drake.smc.bad", imports(bad, "isac_drake.smc.bad"))
    assert len(found) == 4, found  # sim.robot, apps, apps.cli, pydrake.systems.framework
    assert any("isac_drake.sim.robot" in f for f in found)
    assert any("isac_drake.apps.cli" in f for f in found)
    assert any("never imports pydrake" in f for f in found)
    assert violations("isac_drake.apps.bad", imports(bad, "isac_drake.apps.bad")) == []


def test_every_package_is_shipped_by_the_install():
    """A regular install (what .ci/run does) ships only the listed packages."""
    import tomllib

    root = Path(__file__).resolve().parents[1]
    listed = set(tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"][
        "packages"])
    found = {".".join(p.parent.relative_to(root).parts)
             for p in (root / "isac_drake").rglob("__init__.py")}
    assert found <= listed, f"not shipped: {sorted(found - listed)}"
