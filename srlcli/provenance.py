"""What every artefact records about how it was made: the config that defines it and the code version."""

from __future__ import annotations

import subprocess
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf, open_dict

# Keys added after artefacts were made with the behaviour they now name: at this value they are left out of the
# identity, so those artefacts stay current (and naming the default explicitly names the same run).
ADDED_KEYS = {("priors", "reward_variation"): "next",
              ("priors", "objective"): {}, ("priors", "fit"): "gradient", ("priors", "vae_beta"): 1.0,
              ("priors", "decoder_hidden"): [50, 50], ("priors", "model_hidden"): [32, 16],
              ("priors", "sequences"): "window", ("priors", "burn_in"): 0, ("priors", "tbptt"): 0,
              ("state", "standardize"): False, ("state", "append"): [], ("state", "beside"): "",
              ("env", "gym", "draw_action"): True, ("state", "heading"): "angle", ("state", "velocity"): False,
              ("state", "velocity_scale"): 1.0, ("state", "velocity_lag"): 1, ("encoder", "channels_last"): False,
              ("rl", "start_curriculum"): 0, ("rl", "curriculum_gate"): 0.0,
              ("rl", "critics"): 1, ("rl", "policy_delay"): 1, ("rl", "target_noise"): 0.0,
              ("rl", "target_noise_clip"): 0.5,
              ("rl", "reward", "distance"): "euclidean",  # before its parent: then rl.reward is at its default
              ("rl", "reward"): {"collision": "thesis", "shaping": 0.0}}


def config_identity(cfg: DictConfig, ignore: tuple[str, ...]) -> dict[str, Any]:
    """Returns the resolved config without Hydra's node and the ``ignore`` keys (where or how to write or
    run, not what is made): two runs with equal identities produce the same artefact."""
    resolved = OmegaConf.to_container(cfg, resolve=True, enum_to_str=True)
    identity = _without_unset({k: v for k, v in resolved.items() if k not in ignore and k != "hydra"})
    for (*nodes, key), default in ADDED_KEYS.items():
        identity = _without_default(identity, nodes, key, default)
    return identity


def run_config(cfg: DictConfig) -> DictConfig:
    """Returns the config a run records in its config.yaml (and reports to its tracker): ``cfg`` without
    ``logger``, which says where the run was reported, so the run's files are the same whichever it was."""
    out = cfg.copy()
    with open_dict(out):
        out.pop("logger", None)
    return out


def _without_default(d: dict[str, Any], nodes: list[str], key: str, default: Any) -> dict[str, Any]:
    """``d`` without ``key`` under the nested ``nodes`` where it holds ``default`` (copies, never mutates)."""
    if not nodes:
        return {k: v for k, v in d.items() if not (k == key and v == default)}
    head, *rest = nodes
    if not isinstance(d.get(head), dict):
        return d
    return {**d, head: _without_default(d[head], rest, key, default)}


def _without_unset(d: dict[str, Any]) -> dict[str, Any]:
    """Drops None-valued keys at every depth: an optional key left unset (the recurrent encoder's LSTM
    sizes on a late-fusion encoder) must not change the identity of artefacts made before it existed."""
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
