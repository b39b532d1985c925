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
from srlcli.rl.state import EncoderRecord, StateProvider, StateSpec, load_state
from srlcli.torchio import load_payload


def _old_record(info: dict[str, Any]) -> EncoderRecord:
    """An encoder as an actor.pt's ``encoder`` entry (or that entry's ``beside``) named it."""
    return EncoderRecord(info["path"], info.get("sha256", ""), info.get("context"), info.get("precision"))


def _old_actor_spec(payload: dict[str, Any]) -> StateSpec:
    """The state of an actor.pt written before actors saved their ``state``: read from its config and its
    ``encoder`` entry as those actors were read."""
    config, info, state = payload["config"], payload["encoder"], payload["config"]["state"]
    gym, keep, z = config["env"].get("gym"), state.get("ground_truth"), info.get("standardize")
    srl = payload["state_source"] != "gt"
    return StateSpec(payload["state_source"], state.get("heading", "angle"),
                     tuple(gym["ground_truth"]) if gym else None, tuple(keep) if keep is not None else None,
                     tuple(state.get("append") or ()), bool(state.get("velocity")), state.get("velocity_scale", 1.0),
                     state.get("velocity_lag", 1),
                     (tuple(z["mean"]), tuple(z["std"])) if srl and z is not None else None,
                     _old_record(info) if srl else None,
                     _old_record(info["beside"]) if srl and "beside" in info else None)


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
        # the states as the RL run's DDPG saw them, from the encoders it read
        spec = StateSpec.from_dict(payload["state"]) if "state" in payload else _old_actor_spec(payload)
        self.state: StateProvider = load_state(spec)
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
