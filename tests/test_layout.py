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
