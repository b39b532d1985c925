"""The encoder checkpoint (encoder.pt): weights plus everything needed to rebuild and vet them."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import torch
from torch import nn

from srlcli.errors import ArtefactError
from srlcli.files import file_sha256
from srlcli.runtime import stream_dtype
from srlcli.schema import EnvConfig, RobotConfig, observed_shapes
from srlcli.srl.encoders import ObservationSpec, build_encoder
from srlcli.torchio import load_payload, save_payload

FORMAT_VERSION = 1


def save_encoder(path: Path, encoder: nn.Module, encoder_config: dict[str, Any], meta: dict[str, Any]) -> None:
    """Writes the encoder's state dict, plain-type config and ``meta`` to ``path`` atomically."""
    payload = {"format_version": FORMAT_VERSION, "encoder_config": encoder_config,
               "observation_spec": dataclasses.asdict(encoder.spec), "recurrent": bool(encoder.recurrent),
               "state_dict": {k: v.detach().cpu() for k, v in encoder.state_dict().items()}, **meta}
    save_payload(path, payload)


def read_checkpoint(path: Path) -> dict[str, Any]:
    """Returns the checkpoint's contents; raises ArtefactError if missing, unreadable or of another format."""
    payload = load_payload(path, "encoder checkpoint", "run `srl train-srl` for it (again)")
    if payload.get("format_version") != FORMAT_VERSION:
        raise ArtefactError(f"{path} has checkpoint format {payload.get('format_version')}, this srl reads "
                            f"{FORMAT_VERSION}; train it again with `srl train-srl ... overwrite=true`")
    return payload


def check_recurrent(path: Path, payload: dict[str, Any], recurrent: bool, encoder_name: str) -> None:
    """Raises ArtefactError if the checkpoint is recurrent and the config's encoder is not, or the reverse."""
    stored = bool(payload.get("recurrent"))
    if stored == recurrent:
        return
    arch = payload.get("encoder_config", {}).get("arch", "?")
    if stored:
        raise ArtefactError(f"the encoder at {path} is recurrent (an LSTM over sequences, arch {arch}) but "
                            f"encoder={encoder_name} is not; pass encoder=recurrent (or the recurrent config it "
                            "was trained with), or name a non-recurrent encoder.pt")
    raise ArtefactError(f"the encoder at {path} is not recurrent (arch {arch}) but encoder={encoder_name} is; "
                        f"pass encoder={arch}, or name a recurrent encoder.pt")


def load_encoder(path: Path, device: torch.device | str = "cpu", recurrent: bool | None = None,
                 encoder_name: str = "") -> tuple[nn.Module, dict[str, Any]]:
    """Returns (encoder in eval mode on ``device``, in its training precision, checkpoint metadata) for the
    checkpoint at ``path``.
    With ``recurrent`` given, refuses (ArtefactError) a checkpoint that is not what the config names."""
    payload = read_checkpoint(path)
    if recurrent is not None:
        check_recurrent(path, payload, recurrent, encoder_name)
    cfg = dict(payload["encoder_config"])
    spec = ObservationSpec(**{k: tuple(v) if isinstance(v, list) else v
                              for k, v in payload["observation_spec"].items()})
    encoder = build_encoder(cfg.pop("arch"), spec, **cfg)
    encoder.load_state_dict(payload["state_dict"])
    encoder.to(device).eval()
    # In the precision it was trained in, so its states match the run's states.npz; a stage that wants
    # another (train-rl at rollout) sets its own.
    encoder.set_precision(stream_dtype(payload.get("precision", {}).get("name")))
    meta = {k: v for k, v in payload.items() if k != "state_dict"}
    return encoder, meta



def check_encoder_fits(path: Path, meta: dict[str, Any], env: EnvConfig, robot: RobotConfig) -> None:
    """Refuses (ArtefactError) an encoder whose training did not finish, or trained in another room or for other
    sensor shapes than ``robot`` gives in ``env``."""
    epoch, epochs = meta.get("epoch"), meta.get("config", {}).get("priors", {}).get("epochs")
    if epoch is not None and epochs is not None and epoch < epochs:
        raise ArtefactError(f"the encoder at {path} is from an unfinished train-srl run (epoch {epoch} of {epochs}); "
                            "finish it with its `srl train-srl ... resume=true`, then train-rl")
    if meta.get("env") != env.name:
        raise ArtefactError(f"the encoder at {path} was trained in room '{meta.get('env')}', not '{env.name}'; "
                            f"train one with `srl train-srl env={env.name}`")
    spec = meta["observation_spec"]
    want, beams = observed_shapes(env, robot)
    got = list(spec["camera_shape"]) if spec["camera_shape"] is not None else None
    if got is not None and got != want or spec["lidar_beams"] not in (None, beams):
        raise ArtefactError(f"the encoder at {path} expects camera {got} and {spec['lidar_beams']} lidar beams, but "
                            f"this robot gives camera {want} and {beams} beams; train it again "
                            f"with this robot")


def load_fitting_encoder(path: Path, device: torch.device | str, env: EnvConfig, robot: RobotConfig,
                         recurrent: bool | None = None, encoder_name: str = "") -> tuple[nn.Module, dict[str, Any],
                                                                                          dict[str, Any]]:
    """Returns (encoder, checkpoint metadata, what an RL run records of it: path, sha256, priors) for the
    encoder.pt at ``path`` that an RL run in ``env`` with ``robot`` reads; refused as ``load_encoder`` (with
    ``recurrent``) and ``check_encoder_fits`` say."""
    encoder, meta = load_encoder(path, device, recurrent, encoder_name)
    check_encoder_fits(path, meta, env, robot)
    return encoder, meta, {"path": str(path), "sha256": file_sha256(path), "priors": meta.get("priors")}
