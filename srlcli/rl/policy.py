"""A trained actor as a policy outside train-rl: gathering a test set with it (appendix E.1)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch

from srlcli.errors import ArtefactError
from srlcli.noise import OrnsteinUhlenbeckNoise
from srlcli.rl.ddpg import linear_sigma, make_actor
from srlcli.rl.sac import GaussianActor
from srlcli.rl.state import EncoderState, GroundTruthState, JoinedState, wrapped_state
from srlcli.runtime import stream_dtype
from srlcli.srl.checkpoint import load_encoder
from srlcli.torchio import load_payload


def _encoder_state(info: dict[str, Any]) -> EncoderState:
    """The encoder an RL run recorded (its ``encoder`` entry, or that entry's ``beside``) as the run computed its
    states: a recurrent one with the run's context, each in the precision it ran in at rollout."""
    encoder, _ = load_encoder(Path(info["path"]))
    if "context" in info:
        encoder.context = info["context"]
    if "precision" in info:
        encoder.set_precision(stream_dtype(info["precision"]))
    return EncoderState(encoder)


class ActorPolicy:
    """pi(s) + OU noise, clipped to the limits, with the actor's own state source and noise schedule."""

    def __init__(self, path: Path, env_name: str, rng: np.random.Generator):
        payload = load_payload(path, "actor", "run its `srl train-rl` first (or finish it with resume=true)")
        if payload.get("kind") != "actor":
            raise ArtefactError(f"{path} is not an actor checkpoint; name an RL run's actor.pt")
        config = payload["config"]
        if config["env"]["name"] != env_name:
            raise ArtefactError(f"the actor at {path} was trained in room '{config['env']['name']}', "
                                f"not '{env_name}'")
        low, high = payload["action_low"], payload["action_high"]
        heads = payload.get("heads", "navigation")
        self.actor = (GaussianActor(payload["state_dim"], payload["hidden"], low, high) if heads == "gaussian"
                      else make_actor(payload["state_dim"], payload["hidden"], low, high, heads))
        self.actor.load_state_dict(payload["state_dict"])
        self.actor.eval()
        self.low, self.high = np.asarray(low, np.float32), np.asarray(high, np.float32)
        if payload["state_source"] == "gt":
            gym = config["env"].get("gym")
            keep = config["state"].get("ground_truth")
            self.state: Any = GroundTruthState(config["state"].get("heading", "angle"),
                                               tuple(gym["ground_truth"]) if gym else None,
                                               tuple(keep) if keep is not None else None)
        else:
            self.state = _encoder_state(payload["encoder"])
            if "beside" in payload["encoder"]:  # the second encoder's state beside the first (state.beside)
                self.state = JoinedState([self.state, _encoder_state(payload["encoder"]["beside"])])
        # the states as the RL run's DDPG saw them: standardised, with their velocity, then its extras
        z = payload["encoder"].get("standardize") if payload["state_source"] != "gt" else None
        self.state = wrapped_state(self.state, None if z is None else (np.asarray(z["mean"]), np.asarray(z["std"])),
                                   bool(config["state"].get("velocity")), config["state"].get("velocity_scale", 1.0),
                                   config["state"].get("velocity_lag", 1), list(config["state"].get("append") or []))
        n = config["rl"]["noise"]
        self.schedule = (n["sigma_max"], n["sigma_min"], n["decay_episodes"])
        self.noise = OrnsteinUhlenbeckNoise(len(low), n["theta"], n["sigma_max"], rng, mu=n["mu"], dt=n["dt"])
        # as the RL loop: a gym task's noise per unit of half the action range, the rooms' as it is
        box = payload.get("heads", "navigation") == "box"
        self.noise_scale = (self.high - self.low) / 2 if box else np.ones(len(low), np.float32)

    @torch.no_grad()
    def __call__(self, obs: dict, info: dict, noise: np.ndarray) -> np.ndarray:
        s = torch.as_tensor(self.state(obs, info)).unsqueeze(0)
        return np.clip(self.actor(s)[0].numpy() + noise * self.noise_scale, self.low, self.high)

    def on_episode(self, episode: int) -> None:
        """The actor's training schedule: sigma decays linearly over its decay period, episode by episode; a
        recurrent encoder starts the episode from its zero hidden state."""
        self.noise.sigma = linear_sigma(episode, *self.schedule)
        self.state.reset()
