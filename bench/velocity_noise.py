"""How well [s_t, (s_t - s_{t-k}) / k] of a pendulum's learned state can carry the pole's speed.

The learned pendulum state lies on a closed curve around the pole's angle theta, but not on a smooth one:
same-angle frames are the same frame, so the state is a function of theta, and that function wiggles at a
scale finer than a slow step. This splits each run's training states (``states.npz``) into a smooth part, a
fit of 4 harmonics of theta, and the wiggle left over; for comparison it also gives the rms left by a
10-nearest-neighbour fit in (cos theta, sin theta), which follows the wiggle too. Then, over the steps of slow
motion (|theta dot| < 1 rad/s, near balance or rest), the median length of the smooth part's k-step
difference against the rms length of the wiggle's: the difference's signal to noise at lag k
(``state.velocity_lag``). Larger lags average the wiggle out of the difference, k - 1 steps late.

Run: ``.venv/bin/python bench/velocity_noise.py [--env pendulum_pole] [--out-root outputs] RUN [RUN ...]``
(train-srl run names, e.g. ``set3-rgb_pooled_small-seed0``). Informative only: exits 0 unless something raises.
"""

from __future__ import annotations

import argparse

import numpy as np
import yaml
from rich.console import Console
from rich.table import Table
from sklearn.model_selection import cross_val_predict
from sklearn.neighbors import KNeighborsRegressor

from srlcli.data.dataset import load_dataset
from srlcli.runs import dataset_path, srl_run_dir

HARMONICS, SLOW_RADPS = 4, 1.0


def _smooth_fit(states: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """The least-squares fit of ``states`` by a constant and HARMONICS harmonics of theta."""
    basis = np.column_stack([np.ones_like(theta)] + [f(h * theta) for h in range(1, HARMONICS + 1)
                                                     for f in (np.cos, np.sin)])
    weights, *_ = np.linalg.lstsq(basis, states, rcond=None)
    return basis @ weights


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="SRL run names under <out-root>/<env>/srl/")
    parser.add_argument("--env", default="pendulum_pole")
    parser.add_argument("--out-root", default="outputs")
    parser.add_argument("--lags", default="1,3,5")
    args = parser.parse_args()
    lags = [int(k) for k in args.lags.split(",")]
    table = Table(title=f"{args.env}: the learned state's wiggle and its k-step difference at |theta dot| < "
                        f"{SLOW_RADPS:g} rad/s")
    for column in ("run", "radius", "wiggle rms (harmonics)", "left by 10-NN", *(f"signal/noise k={k}" for k in lags)):
        table.add_column(column)
    datasets: dict[str, tuple[np.ndarray, np.ndarray]] = {}  # the runs of one room share its dataset: read once
    for run in args.runs:
        folder = srl_run_dir(args.out_root, args.env, run)
        name = yaml.safe_load((folder / "config.yaml").read_text())["dataset"]
        if name not in datasets:
            arrays = load_dataset(dataset_path(args.out_root, args.env, name)).arrays
            datasets[name] = np.asarray(arrays["pose"], np.float64), np.asarray(arrays["episode"])
        with np.load(folder / "states.npz") as npz:
            states = npz["states"].astype(np.float64)
        pose, episode = (a[:len(states)] for a in datasets[name])
        theta = np.arctan2(pose[:, 1], pose[:, 0])
        smooth = _smooth_fit(states, theta)
        wiggle = states - smooth
        near = cross_val_predict(KNeighborsRegressor(n_neighbors=10), pose[:, :2], states, cv=5)
        cells = []
        for k in lags:
            same = np.flatnonzero(episode[k:] == episode[:-k]) + k  # t with t - k in its episode
            slow = same[np.abs(pose[same, 2]) < SLOW_RADPS]
            signal = np.median(np.linalg.norm(smooth[slow] - smooth[slow - k], axis=1))
            noise = np.sqrt(np.mean(np.sum((wiggle[slow] - wiggle[slow - k]) ** 2, axis=1)))
            cells.append(f"{signal / noise:.2f}")
        radius = np.linalg.norm(smooth - smooth.mean(axis=0), axis=1).mean()
        table.add_row(run, f"{radius:.3f}", f"{np.sqrt(np.mean(np.sum(wiggle ** 2, axis=1))):.4f}",
                      f"{np.sqrt(np.mean(np.sum((states - near) ** 2, axis=1))):.4f}", *cells)
    Console(width=160).print(table)


if __name__ == "__main__":
    main()
