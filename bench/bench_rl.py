"""Env-steps/s of the whole train-rl loop against Stable-Baselines3's DDPG on the same env and state.

Both sides run DDPG with the same sizes (actor and critic 2 x 256, batch 64, replay 5000, one gradient
step per env step taken at the end of each episode, OU noise) on the small square with the learned state:
every observation goes through the same early-fusion encoder (inference included), so the env, the
encoder and the network sizes are equal and only the RL loop differs. The bar: ours at least 1.5x SB3.

Run: ``.venv/bin/python bench/bench_rl.py [--steps 3000] [--repeats 2]``. Stable-Baselines3 is a dev
dependency (pip install -e ".[dev]"). Exits 0 unless something raises; the bar is informative.
"""

from __future__ import annotations

import argparse
import time

import srlcli.sim  # noqa: F401  (first: it imports pybullet with its build-time banner silenced)

# isort: split
import gymnasium as gym
import numpy as np
import torch
from rich.console import Console
from rich.table import Table

from srlcli.config import compose_config
from srlcli.rl.loop import RlLoop
from srlcli.rl.state import StateProvider, StateSpec, build_state
from srlcli.schema import TrainRlConfig, to_object
from srlcli.sim.env import NavigationEnv
from srlcli.srl.encoders import ObservationSpec, build_encoder

BAR = 1.5


def config() -> TrainRlConfig:
    return to_object(compose_config("train_rl", ["state=srl"]), TrainRlConfig)


def encoder_state(c: TrainRlConfig) -> StateProvider:
    torch.manual_seed(0)
    spec = ObservationSpec((c.robot.camera.height_px, c.robot.camera.width_px, 3), c.robot.lidar.num_beams,
                           c.robot.lidar.max_range_m)
    enc = c.encoder
    encoder = build_encoder(enc.arch, spec, state_dim=enc.state_dim, camera_channels=enc.camera_channels,
                            lidar_channels=enc.lidar_channels, stream_width=enc.stream_width, hidden=enc.hidden)
    return build_state(StateSpec("srl"), encoder.eval())


def ours(c: TrainRlConfig, steps: int, seed: int) -> float:
    """Env steps/s of RlLoop (train-rl's loop) over whole episodes until ``steps`` steps are taken."""
    state = encoder_state(c)
    env = NavigationEnv(c.env, c.robot, camera=True)
    try:
        loop = RlLoop(env, state, state.dim, c.rl, seed, torch.device("cpu"))
        start, taken = time.perf_counter(), 0
        while taken < steps:
            taken += loop.run_episode().steps
        return taken / (time.perf_counter() - start)
    finally:
        env.close()


class EncodedObservation(gym.ObservationWrapper):
    """The navigation env with the encoder's state as its observation, for SB3."""

    def __init__(self, env: NavigationEnv, state: StateProvider):
        super().__init__(env)
        self.state = state
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(state.dim,), dtype=np.float32)

    def observation(self, observation):
        return self.state(observation, {})


def stable_baselines3(c: TrainRlConfig, steps: int, seed: int) -> float:
    """Env steps/s of SB3's DDPG with the same sizes, over ``steps`` steps."""
    from stable_baselines3 import DDPG
    from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise

    rl, n = c.rl, c.rl.noise
    env = EncodedObservation(NavigationEnv(c.env, c.robot, camera=True), encoder_state(c))
    try:
        noise = OrnsteinUhlenbeckActionNoise(np.zeros(2), np.full(2, n.sigma_max), theta=n.theta, dt=n.dt)
        model = DDPG("MlpPolicy", env, learning_rate=rl.lr_critic, buffer_size=rl.replay_size,
                     learning_starts=rl.batch_size, batch_size=rl.batch_size, tau=1 - rl.rho, gamma=rl.gamma,
                     train_freq=(1, "episode"), gradient_steps=-1, action_noise=noise,
                     policy_kwargs={"net_arch": list(rl.hidden)}, seed=seed, device="cpu", verbose=0)
        start = time.perf_counter()
        model.learn(total_timesteps=steps)
        return model.num_timesteps / (time.perf_counter() - start)
    finally:
        env.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--threads", type=int, default=1, help="torch CPU threads for both (train-rl's default: 1)")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    c = config()
    best = {"srl train-rl": 0.0, "Stable-Baselines3 DDPG": 0.0}
    for r in range(args.repeats):  # interleaved, best of each
        best["srl train-rl"] = max(best["srl train-rl"], ours(c, args.steps, r))
        best["Stable-Baselines3 DDPG"] = max(best["Stable-Baselines3 DDPG"], stable_baselines3(c, args.steps, r))
    base = best["Stable-Baselines3 DDPG"]
    table = Table(title=f"DDPG on {c.env.name}, state = {c.encoder.name} encoder, {args.steps} env steps, "
                        f"best of {args.repeats} (torch threads {torch.get_num_threads()})")
    for col in ("loop", "env steps/s", "vs SB3"):
        table.add_column(col)
    for name, rate in best.items():
        table.add_row(name, f"{rate:,.0f}", f"{rate / base:.2f}x")
    console = Console()
    console.print(table)
    ratio = best["srl train-rl"] / base
    console.print(f"{'PASS' if ratio >= BAR else 'MISS'}: srl train-rl is {ratio:.2f}x SB3 (bar {BAR}x)")


if __name__ == "__main__":
    main()
