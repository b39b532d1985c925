"""PixelTask pixel steps/s against the bare Gymnasium render floor, in the same run.

For each task (Pendulum-v1 and LunarLanderContinuous-v3, conf/env/pendulum.yaml and lunar_lander.yaml), measured
``--repeats`` times, interleaved (floor, task, floor, task, ...) so that machine noise hits both alike, and the
median of the repeats kept:

* floor: the bare ``gymnasium.make(id, render_mode="rgb_array", max_episode_steps=env.max_steps)``, per step one
         ``env.step(action)`` and one ``env.render()`` (the full-size frame, no resize, nothing else).
* task:  ``srlcli.sim.gym_task.PixelTask.step`` (the same step and render, plus the area resize to
         ``env.gym.image_hw``, action checks, clipping and the info dict).

Both sides run the same actions (sampled once from the task's seeded action space), start from
``reset(seed=--seed)``, take ``--warmup`` untimed steps first and reset on episode end (resets are not timed).
The bar: the pixel task keeps at least 0.8x the bare render floor (informative: PASS / MISS).

Then, for the pixel encoders of conf/encoder/ (``--encoders``), one training step's time: forward, a loss and
backward, and an Adam step on 2 x 256 frames of 100 x 100 (the batch a continuous prior set trains on), at the
sweeps' one thread and at two; the median of ``--repeats`` after one untimed step.

Run: ``.venv/bin/python bench/bench_gym.py [--steps 500] [--repeats 3] [--profile] [--encoders ...]``. Always
exits 0 (it is a measurement, not a test).
"""

from __future__ import annotations

import os

# the tasks draw with pygame: headless, before anything imports it
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

# isort: split
import argparse
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np
import torch
from bench_env import profile_env  # bench/ is on the path of a script run from it
from omegaconf import OmegaConf
from rich.console import Console
from rich.table import Table

from srlcli.config import compose_config, load_room
from srlcli.sim.gym_task import PixelTask
from srlcli.srl.encoders import ObservationSpec, build_encoder, encoder_options

BAR = 0.8  # PixelTask steps/s must be at least this fraction of the bare render floor's
TASKS = ("pendulum", "lunar_lander")


@dataclass
class Result:
    steps: int
    times_s: list[float] = field(default_factory=list)
    resets: int = 0

    @property
    def median_s(self) -> float:
        return statistics.median(self.times_s)

    @property
    def rate(self) -> float:
        """Steps per second of the median repeat."""
        return self.steps / self.median_s


def timed_run(env: gym.Env, actions: np.ndarray, seed: int, warmup: int, render: bool) -> tuple[float, int]:
    """env.step (and env.render, for the bare floor) over actions, the first ``warmup`` untimed; returns (timed
    seconds, resets)."""
    env.reset(seed=seed)
    elapsed, resets, clock = 0.0, 0, time.perf_counter
    step, draw = env.step, (env.render if render else lambda: None)
    for k, action in enumerate(actions):
        t0 = clock()
        _, _, terminated, truncated, _ = step(action)
        draw()
        t1 = clock()
        if k >= warmup:
            elapsed += t1 - t0
        if terminated or truncated:
            env.reset()
            resets += k >= warmup
    return elapsed, resets


ENCODER_LAYOUTS = ("default", "relu_first", "channels_last")  # the timed variants of each pixel encoder


def _relu_first(stream: torch.nn.Sequential) -> torch.nn.Sequential:
    """The stream with each ReLU back before its max pooling, fig. 4.6's order (the encoders pool first: the
    same values and gradients, a quarter of the ReLU's work): the baseline the reorder is timed against."""
    layers = list(stream)
    for i in range(len(layers) - 1):
        if isinstance(layers[i], torch.nn.MaxPool2d) and isinstance(layers[i + 1], torch.nn.ReLU):
            layers[i], layers[i + 1] = torch.nn.ReLU(), layers[i]
    return torch.nn.Sequential(*layers)


def encoder_step(name: str, frames: int = 512, layout: str = "default") -> Callable[[], float]:
    """One training step of conf/encoder/<name>.yaml on ``frames`` random 100 x 100 frames, as a function that
    takes it and returns its seconds; its first step (which allocates) is taken here, untimed. ``layout``: the
    encoder as configured, with fig. 4.6's ReLU-then-pool order, or with encoder.channels_last."""
    cfg = compose_config("train_srl", ["env=pendulum", f"encoder={name}"]).encoder
    torch.manual_seed(0)
    options = encoder_options(OmegaConf.to_container(cfg, resolve=True))
    encoder = build_encoder(cfg.arch, ObservationSpec((100, 100, 3), None),
                            **{**options, "channels_last": layout == "channels_last"})
    if layout == "relu_first":
        encoder.camera_stream = _relu_first(encoder.camera_stream)
    opt = torch.optim.Adam(encoder.parameters())
    obs = {"camera": torch.randint(0, 256, (frames, 100, 100, 3), dtype=torch.uint8),
           "lidar": torch.zeros(frames, 0)}

    def step() -> float:
        t0 = time.perf_counter()
        encoder(obs).pow(2).mean().backward()
        opt.step()
        opt.zero_grad()
        return time.perf_counter() - t0

    step()
    return step


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--tasks", nargs="+", default=list(TASKS), choices=TASKS, help="tasks, conf/env/<name>.yaml")
    p.add_argument("--steps", type=int, default=500, help="timed steps per repeat, floor and task (default 500)")
    p.add_argument("--warmup", type=int, default=20, help="untimed steps before each measurement")
    p.add_argument("--repeats", type=int, default=3, help="interleaved repeats per measurement; the median is kept")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--profile", action="store_true", help="also print a cProfile of PixelTask.step per task")
    p.add_argument("--encoders", nargs="*", default=["rgb_pooled", "rgb_pooled_small"],
                   help="pixel encoders (conf/encoder/) whose training step to time; none: skip")
    args = p.parse_args(argv)
    if min(args.steps, args.repeats) < 1 or args.warmup < 0:
        p.error("--steps and --repeats must be >= 1, --warmup >= 0")
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    console = Console()
    if not console.is_terminal:  # piped (make, CI): rich would wrap the table at 80 columns
        console.width = 110
    rows, profiles, verdicts, ids = [], [], [], []
    for name in args.tasks:
        room = load_room(name)
        task = PixelTask(room)
        floor = gym.make(room.gym.id, render_mode="rgb_array", max_episode_steps=room.max_steps)
        try:
            space = task.action_space
            space.seed(args.seed)
            actions = np.stack([space.sample() for _ in range(args.warmup + args.steps)])
            floor.reset(seed=args.seed)
            frame_hw = np.asarray(floor.render()).shape[:2]
            results = {"floor": Result(args.steps), "task": Result(args.steps)}
            for _ in range(args.repeats):  # interleaved rounds: floor, task
                for key, env, render in (("floor", floor, True), ("task", task, False)):
                    elapsed, resets = timed_run(env, actions, args.seed, args.warmup, render)
                    results[key].times_s.append(elapsed)
                    results[key].resets = resets
            if args.profile:
                profiles.append((name, profile_env(task, actions, args.seed, top=20)))
        finally:
            task.close()
            floor.close()
        f, t = results["floor"], results["task"]
        ratio = t.rate / f.rate
        h, w = room.gym.image_hw
        rows.append((name, f"{frame_hw[1]}x{frame_hw[0]}", f"{w}x{h}", f"{f.resets}/{t.resets}",
                     f"{f.rate:,.0f}", f"{1e3 / f.rate:.2f}", f"{t.rate:,.0f}", f"{1e3 / t.rate:.2f}",
                     f"{ratio:.2f}x", "PASS" if ratio >= BAR else "MISS"))
        verdicts.append((name, ratio))
        ids.append(f"{name} = {room.gym.id}")

    console.print(f"median of {args.repeats} interleaved repeats of {args.steps} steps, {args.warmup} warm-up "
                  f"steps each, seed {args.seed}; resets are not timed", markup=False, highlight=False)
    table = Table(title="pixel task throughput against the bare render floor", caption=", ".join(ids))
    for col, justify in (("task", "left"), ("frame", "right"), ("camera", "right"), ("resets", "right"),
                         ("floor steps/s", "right"), ("floor ms/step", "right"), ("task steps/s", "right"),
                         ("task ms/step", "right"), ("task / floor", "right"), (f">= {BAR}x", "left")):
        table.add_column(col, justify=justify, no_wrap=col == "task")
    for row in rows:
        table.add_row(*row)
    console.print(table)
    for name, text in profiles:
        print(f"cProfile of PixelTask.step, {name}:\n{text}", flush=True)
    for name, ratio in verdicts:
        console.print(f"{name}: task/floor = {ratio:.2f}x (bar: the pixel task keeps at least {BAR}x the bare "
                      f"render floor) {'PASS' if ratio >= BAR else 'MISS'}", markup=False, highlight=False)
    if args.encoders:
        steps = Table(title="one encoder training step on 2 x 256 frames of 100 x 100 (s, median; 1 thread unless "
                            "named)")
        # fig. 4.6 order: ReLU then pool (the baseline); default: pool then ReLU, NCHW; channels_last: NHWC
        for col in ("encoder", "fig. 4.6 order", "default", "default, 2 threads", "channels_last",
                    "fig. 4.6 / default", "default / channels_last"):
            steps.add_column(col, justify="left" if col == "encoder" else "right", no_wrap=col == "encoder")
        for name in args.encoders:
            torch.set_num_threads(1)
            steps_of = {layout: encoder_step(name, layout=layout) for layout in ENCODER_LAYOUTS}
            seconds = {layout: [] for layout in ENCODER_LAYOUTS}
            for _ in range(args.repeats):  # interleaved rounds, one step each, so a busy core slows all alike
                for layout, step in steps_of.items():
                    seconds[layout].append(step())
            t = {layout: statistics.median(v) for layout, v in seconds.items()}
            torch.set_num_threads(2)
            two_threads = steps_of["default"]
            two_threads()  # untimed: the second thread's pool starts
            two = statistics.median(two_threads() for _ in range(args.repeats))
            del steps_of
            steps.add_row(name, f"{t['relu_first']:.2f}", f"{t['default']:.2f}", f"{two:.2f}",
                          f"{t['channels_last']:.2f}", f"{t['relu_first'] / t['default']:.2f}x",
                          f"{t['default'] / t['channels_last']:.2f}x")
        console.print(steps)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
