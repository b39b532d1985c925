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
STAGES = ("collect", "train_srl", "train_rl", "evaluate", "plot", "compare", "sweep", "report", "calibrate")
FORBIDDEN = ("srlcli.srl", "srlcli.rl", "srlcli.sim") + tuple(f"srlcli.{stage}" for stage in STAGES)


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
    # The orchestrators (sweep, calibrate) run stages through importlib by name, as a user would run them.
    others = [f"srlcli.{s}" for s in STAGES if s != stage]
    reached = [m for m in _imported_modules(PACKAGE_DIR / f"{stage}.py") if m in others]
    assert not reached, f"srlcli/{stage}.py imports the stage {reached}"


@pytest.mark.parametrize("package", ["srl", "rl", "sim", "analysis", "plots", "data"])
def test_no_library_package_imports_a_stage(package: str):
    stages = [f"srlcli.{s}" for s in STAGES]
    for path in sorted((PACKAGE_DIR / package).glob("*.py")):
        reached = [m for m in _imported_modules(path) if any(m == s or m.startswith(s + ".") for s in stages)]
        assert not reached, f"srlcli/{package}/{path.name} imports the stage {reached}"


def test_the_gym_registration_does_not_import_the_env_at_load():
    # sim/__init__ registers the ids on import; registration loading sim.env at its top closed an import cycle.
    tree = ast.parse((PACKAGE_DIR / "sim" / "registration.py").read_text())
    top = [n for n in tree.body if isinstance(n, ast.Import | ast.ImportFrom)]
    assert all(getattr(n, "module", None) != "srlcli.sim.env" for n in top)
