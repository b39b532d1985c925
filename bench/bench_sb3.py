"""Env-steps/s of Stable-Baselines3's SAC on our learned state against the train-rl loop's SAC (rl=sac) and DDPG on
the same state.

Both train on the small square with the state of one early-fusion encoder, saved as a train-srl encoder.pt
and read back through the one artefact loader: ours as train-rl computes it (``build_state``), SB3's through
``srlcli.rl.wrappers.LearnedState`` with its actions rescaled to [-1, 1] (``srlcli.sim.wrappers.for_sb3``).
Same sizes on both SACs: rl=sac's networks 2 x 256, learning rates 3e-4, tau 0.005, automatic entropy tuning,
with batch 64 and replay 5000 on both, updates starting once the replay holds a batch, one gradient step per env
step taken at the end of each episode. The DDPG row is the thesis's learner at its own sizes (batch 64): SAC does
more per update (two critics and an entropy coefficient), so that ratio is of the algorithms, not the loops
(bench/bench_rl.py compares the loops on DDPG). Beside the wall-clock rate, the CPU time this process
spent per env step: on a machine shared with other jobs it moves far less than the rate does.

Run: ``.venv/bin/python bench/bench_sb3.py [--steps 1500] [--repeats 2]`` (about a minute on a quiet machine).
Exits 0 unless something raises.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import srlcli.sim  # noqa: F401  (first: it imports pybullet with its build-time banner silenced)

# isort: split
import torch
from rich.console import Console
from rich.table import Table

from srlcli.config import compose_config
from srlcli.rl.loop import RlLoop
from srlcli.rl.state import StateSpec, build_state
from srlcli.rl.wrappers import LearnedState
from srlcli.schema import TrainRlConfig, to_object
from srlcli.sim.env import NavigationEnv
from srlcli.sim.wrappers import for_sb3
from srlcli.srl.checkpoint import load_encoder, save_encoder
from srlcli.srl.encoders import ObservationSpec, build_encoder, encoder_options

OURS, OURS_SAC, SB3 = "srl train-rl DDPG", "srl train-rl SAC", "SB3 SAC"
SAC_SIZES = ("rl=sac", "rl.batch_size=64", "rl.replay_size=5000")  # the sizes both SACs run at here


def config(*overrides: str) -> TrainRlConfig:
    return to_object(compose_config("train_rl", ["state=srl", "rl.evaluation.episodes=0", *overrides]),
                     TrainRlConfig)


def saved_encoder(c: TrainRlConfig, folder: Path) -> Path:
    """Returns the path of a fresh (untrained) encoder of train-rl's default config, saved as train-srl saves one."""
    torch.manual_seed(0)
    spec = ObservationSpec((c.robot.camera.height_px, c.robot.camera.width_px, 3), c.robot.lidar.num_beams,
                           c.robot.lidar.max_range_m)
    options = encoder_options({"state_dim": c.encoder.state_dim, "camera_channels": list(c.encoder.camera_channels),
                               "lidar_channels": list(c.encoder.lidar_channels),
                               "stream_width": c.encoder.stream_width, "hidden": list(c.encoder.hidden)})
    path = folder / "encoder.pt"
    save_encoder(path, build_encoder(c.encoder.arch, spec, **options), {"arch": c.encoder.arch, **options},
                 {"env": c.env.name})
    return path


def ours(c: TrainRlConfig, encoder_path: Path, steps: int, seed: int) -> tuple[float, float]:
    """Returns (env steps/s, CPU ms per env step) of RlLoop (train-rl's loop) over whole episodes until
    ``steps`` steps are taken."""
    state = build_state(StateSpec("srl"), load_encoder(encoder_path)[0])
    env = NavigationEnv(c.env, c.robot, camera=True)
    try:
        loop = RlLoop(env, state, state.dim, c.rl, seed, torch.device("cpu"))
        start, cpu, taken = time.perf_counter(), time.process_time(), 0
        while taken < steps:
            taken += loop.run_episode().steps
        return taken / (time.perf_counter() - start), 1e3 * (time.process_time() - cpu) / taken
    finally:
        env.close()


def stable_baselines3(c: TrainRlConfig, encoder_path: Path, steps: int, seed: int) -> tuple[float, float]:
    """Returns (env steps/s, CPU ms per env step) of SB3's SAC with the same sizes on the LearnedState env,
    over ``steps`` steps (to the end of the episode that reaches them, as ours)."""
    from stable_baselines3 import SAC

    rl = c.rl
    env = for_sb3(LearnedState(NavigationEnv(c.env, c.robot, camera=True), encoder_path))
    try:
        model = SAC("MlpPolicy", env, learning_rate=rl.lr_critic, ent_coef=f"auto_{rl.alpha_init:g}",
                    buffer_size=rl.replay_size,
                    learning_starts=rl.batch_size, batch_size=rl.batch_size, tau=1 - rl.rho, gamma=rl.gamma,
                    train_freq=(1, "episode"), gradient_steps=-1, policy_kwargs={"net_arch": list(rl.hidden)},
                    seed=seed, device="cpu", verbose=0)
        from stable_baselines3.common.logger import Logger
        model.set_logger(Logger(None, []))  # no output, and no logger folder in /tmp
        start, cpu = time.perf_counter(), time.process_time()
        model.learn(total_timesteps=steps)
        taken = model.num_timesteps
        return taken / (time.perf_counter() - start), 1e3 * (time.process_time() - cpu) / taken
    finally:
        env.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1500)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--threads", type=int, default=1, help="torch CPU threads for both (train-rl's default: 1)")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    c, sac = config(), config(*SAC_SIZES)
    best = {OURS: (0.0, float("inf")), OURS_SAC: (0.0, float("inf")), SB3: (0.0, float("inf"))}  # steps/s, CPU ms
    with tempfile.TemporaryDirectory() as folder:
        encoder_path = saved_encoder(c, Path(folder))
        for r in range(args.repeats):  # interleaved, best of each
            for name, run, cfg in ((OURS, ours, c), (OURS_SAC, ours, sac), (SB3, stable_baselines3, sac)):
                rate, ms = run(cfg, encoder_path, args.steps, r)
                best[name] = (max(best[name][0], rate), min(best[name][1], ms))
    table = Table(title=f"{c.env.name}, {c.encoder.name} state, {args.steps} env steps, best of {args.repeats}, "
                        f"{torch.get_num_threads()} torch thread(s)")
    for col in ("algorithm", "env steps/s", "vs SAC", "CPU ms/step", "CPU vs SAC"):
        table.add_column(col)
    for name, (rate, ms) in best.items():
        table.add_row(name, f"{rate:,.0f}", f"{rate / best[SB3][0]:.2f}x", f"{ms:.2f}", f"{best[SB3][1] / ms:.2f}x")
    Console().print(table)


if __name__ == "__main__":
    main()
