"""Where the package's own files live: the Hydra configs and the packaged assets. Where runs live is
``srlcli.runs``."""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def conf_dir() -> Path:
    """Returns the Hydra config folder: ``conf/`` in a checkout, ``srlcli/conf`` in an installed wheel."""
    return Path(str(resources.files("srlcli.conf")))


def asset_path(name: str) -> Path:
    """Returns the path of a packaged asset such as the robot's URDF."""
    return Path(str(resources.files("srlcli.sim") / "assets" / name))
