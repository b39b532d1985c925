"""The package's layering: the config schema depends on no library package or stage, and the registries the
library keys on config names hold exactly the names the schema accepts."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import srlcli.schema as schema
from srlcli.rl import reward, state
from srlcli.srl import encoders, pairing, priors

SCHEMA_DIR = Path(schema.__file__).parent
# The stages (each with one entry point, ``run(cfg) -> StageResult``) and the commands that run stages.
STAGES = ("collect", "train_srl", "train_rl", "evaluate", "plot", "compare", "report", "archive")
ORCHESTRATORS = ("sweep", "calibrate", "pages", "multirun", "plan")
FORBIDDEN = ("srlcli.srl", "srlcli.rl", "srlcli.sim") + tuple(f"srlcli.{m}" for m in (*STAGES, *ORCHESTRATORS))


def _imported_modules(path: Path) -> list[str]:
    """Every module ``path`` imports, at any depth (lazy imports in functions too), as absolute names."""
    imported = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            imported += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, f"{path.name}: relative import of {node.module!r}; import srlcli.schema.*"
            imported += [node.module] + [f"{node.module}.{alias.name}" for alias in node.names]
    return imported


@pytest.mark.parametrize("path", sorted(SCHEMA_DIR.glob("*.py")), ids=lambda p: p.name)
def test_schema_imports_no_library_package_nor_stage(path: Path):
    reached = [m for m in _imported_modules(path) if any(m == f or m.startswith(f + ".") for f in FORBIDDEN)]
    assert not reached, f"srlcli/schema/{path.name} imports {reached}"


def test_the_schema_is_a_package_of_modules():
    # The test above checks what it finds: an empty or renamed package would pass it silently.
    assert {"__init__.py", "checks.py", "world.py", "srl.py", "rl.py"} <= {p.name for p in SCHEMA_DIR.glob("*.py")}


def test_registries_are_keyed_on_the_schema_names():
    # Same names in the same order: the schema's "known: ..." messages list them as the registries do.
    assert tuple(encoders.ARCHITECTURES) == schema.ARCHITECTURE_NAMES
    assert tuple(priors.PRIORS) == schema.PRIOR_NAMES
    assert tuple(state.APPENDABLE) == schema.APPENDABLE_NAMES


def test_option_lists_are_the_schemas_own():
    assert encoders.CONTEXTS is schema.CONTEXTS
    assert pairing.REWARD_VARIATIONS is schema.REWARD_VARIATIONS
    assert reward.COLLISION_OPTIONS is schema.COLLISION_OPTIONS
    assert reward.DISTANCE_OPTIONS is schema.DISTANCE_OPTIONS


PACKAGE_DIR = SCHEMA_DIR.parent


@pytest.mark.parametrize("stage", STAGES)
def test_no_stage_imports_another_stage(stage: str):
    others = [f"srlcli.{s}" for s in (*STAGES, *ORCHESTRATORS, "stages", "cli") if s != stage]
    reached = [m for m in _imported_modules(PACKAGE_DIR / f"{stage}.py") if m in others]
    assert not reached, f"srlcli/{stage}.py imports {reached}"


@pytest.mark.parametrize("orchestrator", ORCHESTRATORS)
def test_orchestrators_run_stages_through_their_entry_points(orchestrator: str):
    # sweep, calibrate, pages and the end of a multirun call srlcli.stages.run_stage, never a stage's module
    reached = [m for m in _imported_modules(PACKAGE_DIR / f"{orchestrator}.py")
               if m in {f"srlcli.{s}" for s in STAGES}]
    assert not reached, f"srlcli/{orchestrator}.py imports the stage {reached}: call srlcli.stages.run_stage"


def test_every_stage_has_one_entry_point_in_the_registry():
    from srlcli import stages

    assert set(stages.STAGES) == set(STAGES)
    for stage in STAGES:
        tree = ast.parse((PACKAGE_DIR / f"{stage}.py").read_text())
        defined = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
        assert "run" in defined and "main" not in defined, f"srlcli/{stage}.py: its entry point is run(cfg)"


SOURCES = sorted(PACKAGE_DIR.rglob("*.py"))


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: p.relative_to(PACKAGE_DIR).as_posix())
def test_no_module_is_loaded_by_name(path: Path):
    # A call a reader cannot follow: importlib.import_module or __import__ on a module named in a string.
    tree = ast.parse(path.read_text())
    calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call)]
    named = [ast.unparse(n.func) for n in calls if ast.unparse(n.func).endswith(("import_module", "__import__"))]
    assert not named, f"{path.name} loads modules by name: {named}"


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: p.relative_to(PACKAGE_DIR).as_posix())
def test_no_module_keeps_results_in_a_global(path: Path):
    # Failures and results travel in return values (StageResult, records), never in a module-level list or dict.
    # The one exception is the set of file locks this process holds (srlcli/files.py), which is state of
    # the process, not a result.
    tree = ast.parse(path.read_text())
    buckets = [ast.unparse(t) for node in tree.body if isinstance(node, ast.Assign | ast.AnnAssign)
               and node.value is not None and ast.unparse(node.value) in ("[]", "{}", "set()", "list()", "dict()")
               for t in (node.targets if isinstance(node, ast.Assign) else [node.target])]
    allowed = {"files.py": {"_HELD"}}.get(path.relative_to(PACKAGE_DIR).as_posix(), set())
    assert set(buckets) <= allowed, f"{path.name} keeps module-level mutable state: {buckets}"


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: p.relative_to(PACKAGE_DIR).as_posix())
def test_no_function_is_longer_than_80_lines(path: Path):
    tree = ast.parse(path.read_text())
    long = [f"{n.name} ({n.end_lineno - n.lineno + 1} lines)" for n in ast.walk(tree)
            if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef) and n.end_lineno - n.lineno + 1 > 80]
    assert not long, f"{path.name}: split {', '.join(long)}"


def test_the_sweep_keeps_the_job_and_nothing_else():
    # what happens at the end of a multirun is srlcli/multirun.py's
    assert len((PACKAGE_DIR / "sweep.py").read_text().splitlines()) <= 250


@pytest.mark.parametrize("package", ["srl", "rl", "sim", "analysis", "plots", "data"])
def test_no_library_package_imports_a_stage(package: str):
    stages = [f"srlcli.{s}" for s in STAGES]
    for path in sorted((PACKAGE_DIR / package).glob("*.py")):
        reached = [m for m in _imported_modules(path) if any(m == s or m.startswith(s + ".") for s in stages)]
        assert not reached, f"srlcli/{package}/{path.name} imports the stage {reached}"


def test_the_gym_registration_does_not_import_the_env_at_load():
    # sim/__init__ imports registration at its top; registration loading sim.env there would close an import cycle.
    tree = ast.parse((PACKAGE_DIR / "sim" / "registration.py").read_text())
    top = [n for n in tree.body if isinstance(n, ast.Import | ast.ImportFrom)]
    assert all(getattr(n, "module", None) != "srlcli.sim.env" for n in top)


@pytest.mark.parametrize("package", ["plots", "analysis"])
def test_plotting_and_analysis_drive_no_simulator_nor_training_package(package: str):
    banned = ("srlcli.sim", "srlcli.rl", "srlcli.srl")
    for path in sorted((PACKAGE_DIR / package).glob("*.py")):
        reached = [m for m in _imported_modules(path) if any(m == b or m.startswith(b + ".") for b in banned)]
        assert not reached, f"srlcli/{package}/{path.name} imports {reached}"
