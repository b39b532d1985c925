"""A run's identity and provenance: the config that defines what it makes, its digest, and the code, machine and
package versions that made it."""

from __future__ import annotations

import hashlib
import json
import os
import platform
import subprocess
from collections.abc import Mapping
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf, open_dict


def config_identity(cfg: DictConfig, ignore: tuple[str, ...]) -> dict[str, Any]:
    """Returns the resolved config without Hydra's node and the ``ignore`` keys (where or how to write or
    run, not what is made): two runs with equal identities produce the same artefact."""
    resolved = OmegaConf.to_container(cfg, resolve=True, enum_to_str=True)
    return _without_unset({k: v for k, v in resolved.items() if k not in ignore and k != "hydra"})


def run_config(cfg: DictConfig) -> DictConfig:
    """Returns the config a run records in its config.yaml (and reports to its tracker): ``cfg`` without
    ``logger``, which says where the run was reported, so the run's files are the same whichever it was."""
    out = cfg.copy()
    with open_dict(out):
        out.pop("logger", None)
    return out


def identity_digest(identity: dict[str, Any]) -> str:
    """Returns 16 hex digits of the SHA-256 of an identity's canonical JSON: equal digests, the same run's
    numbers (at one numerics version)."""
    return hashlib.sha256(json.dumps(identity, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _without_unset(d: dict[str, Any]) -> dict[str, Any]:
    """Drops None-valued keys at every depth: an optional key left unset (the recurrent encoder's LSTM sizes on
    a late-fusion encoder) names nothing the run computes with."""
    return {k: _without_unset(v) if isinstance(v, dict) else v for k, v in d.items() if v is not None}


def git_commit() -> str:
    """Returns the git commit of the srl source tree (with -dirty), or "unknown" outside a checkout."""
    try:
        out = subprocess.run(["git", "describe", "--always", "--dirty", "--abbrev=40"],
                             cwd=Path(__file__).parent, capture_output=True, text=True, timeout=5)
        return out.stdout.strip() if out.returncode == 0 else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def flatten(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """``d``'s leaves keyed by their dotted paths (``priors.weights.causality_continuous``)."""
    flat: dict[str, Any] = {}
    for key, value in d.items():
        name = f"{prefix}{key}"
        flat.update(flatten(value, name + ".") if isinstance(value, Mapping) else {name: value})
    return flat


def config_diff(old: dict[str, Any], new: dict[str, Any], limit: int = 3) -> str:
    """Returns the keys that differ between two identities, as 'key: old -> new; ...' (at most ``limit``)."""
    a, b = flatten(old), flatten(new)
    changed = [f"{k}: {a.get(k, '<unset>')!r} -> {b.get(k, '<unset>')!r}" for k in sorted(set(a) | set(b))
               if a.get(k) != b.get(k)]
    more = f" and {len(changed) - limit} more" if len(changed) > limit else ""
    return "; ".join(changed[:limit]) + more


# The packages whose versions can change a run's numbers, or how its records are read.
PACKAGES = ("torch", "numpy", "pybullet", "gymnasium", "scipy", "scikit-learn", "pandas", "hydra-core", "omegaconf")


@cache
def machine() -> str:
    """The processor and core count this runs on (timings and last bits depend on it)."""
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores, {platform.system()}"


@cache
def package_versions() -> dict[str, str]:
    """The installed versions of ``PACKAGES`` (and Python), "-" for one not installed."""
    versions = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "-"
    return versions


def provenance() -> dict[str, Any]:
    """What made a record: the commit, the machine, the package versions and the numerics version."""
    from srlcli import NUMERICS_VERSION, __version__

    return {"commit": git_commit(), "machine": machine(), "packages": package_versions(),
            "numerics_version": NUMERICS_VERSION, "srl_version": __version__}
