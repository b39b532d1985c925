"""srl collect: explore a room at random with OU noise and write the SRL dataset (thesis 4.2.2)."""

from __future__ import annotations

import datetime as dt
import time
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from srlcli import __version__
from srlcli.data.dataset import load_dataset, read_meta, save_dataset
from srlcli.data.exploration import explore
from srlcli.noise import OrnsteinUhlenbeckNoise
from srlcli.outcome import StageResult
from srlcli.plots.preview import dataset_preview
from srlcli.progress import progress_bar, stderr_console
from srlcli.runs import (
    RL_FILES,
    Decision,
    Found,
    atomic_write,
    config_identity,
    dataset_config_path,
    dataset_path,
    dataset_preview_path,
    decide,
    ensure_writable_dir,
    file_lock,
    git_commit,
    rl_run_dir,
)
from srlcli.schema import CollectConfig, to_object, validate_collect
from srlcli.sim.registration import open_env

# Keys that say where or how to write, not what the dataset is.
_NOT_IDENTITY = ("overwrite", "out_root", "preview_frames")


def _restore_companions(path: Path, cfg: DictConfig, c: CollectConfig) -> list[str]:
    """Rewrites a complete dataset's config YAML or preview figure if one is missing (both follow from
    the dataset and its config); returns the names of those rewritten."""
    restored = []
    config_yaml, preview = dataset_config_path(path), dataset_preview_path(path)
    if not config_yaml.exists():
        with atomic_write(config_yaml) as tmp:
            tmp.write_text(OmegaConf.to_yaml(cfg, resolve=True))
        restored.append(config_yaml.name)
    if not preview.exists():
        dataset_preview(load_dataset(path).arrays, c.env, c.robot.lidar.max_range_m, preview,
                        frames=c.preview_frames)
        restored.append(preview.name)
    return restored


def run(cfg: DictConfig) -> StageResult:
    """Runs the stage for a composed ``collect`` config; returns the dataset file as the run."""
    c: CollectConfig = to_object(cfg, CollectConfig)
    validate_collect(c)
    console = stderr_console()
    path = dataset_path(c.out_root, c.env.name, c.name)
    with file_lock(path, wait=False):  # no other process may write this dataset meanwhile
        return StageResult("collect", run=_collect(cfg, c, path, console))


def _collect(cfg: DictConfig, c: CollectConfig, path: Path, console) -> Path:
    identity = config_identity(cfg, _NOT_IDENTITY)
    policy = None
    if c.policy == "random":  # so that datasets gathered before the policy keys existed keep their identity
        identity.pop("policy", None)
        identity.pop("actor_run", None)
    else:
        from srlcli.rl.policy import ActorPolicy

        actor_file = rl_run_dir(c.out_root, c.env.name, c.actor_run) / RL_FILES["actor"]
        policy = ActorPolicy(actor_file, c.env.name, np.random.default_rng(c.seed))
    found = Found(read_meta(path).get("config", {}), finished=True) if path.exists() else None
    if decide("dataset", path, found, identity, c.overwrite, rename="name=<other>") == Decision.done:
        restored = _restore_companions(path, cfg, c)
        console.print(f"dataset [bold]{path}[/] already exists with this config ({c.samples} samples); "
                      + (f"rewrote its missing {' and '.join(restored)}" if restored else "nothing to do"))
        return path
    ensure_writable_dir(path.parent)

    env = open_env(c.env, c.robot)
    start = time.perf_counter()
    try:
        noise = (OrnsteinUhlenbeckNoise(env.action_space.shape[0], c.noise.theta, c.noise.sigma,
                                        np.random.default_rng(c.seed), mu=c.noise.mu, dt=c.noise.dt)
                 if policy is None else policy.noise)
        with progress_bar(f"collect {c.env.name}", c.samples, unit="samples") as bar:
            def on_step(done: int, episodes: int) -> None:
                if done % 100 == 0 or done == c.samples:
                    bar.update(0, completed=done, status=f"{episodes} episodes")

            arrays = explore(env, c.samples, noise, c.seed, on_step, policy,
                             None if policy is None else policy.on_episode)
    finally:
        env.close()
    seconds = time.perf_counter() - start

    meta = {"config": identity, "seed": c.seed, "srl_version": __version__, "git_commit": git_commit(),
            "created_utc": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
            "collect_seconds": round(seconds, 2)}
    written: list[Path] = []
    try:
        preview = dataset_preview_path(path)
        dataset_preview(arrays, c.env, c.robot.lidar.max_range_m, preview, frames=c.preview_frames)
        written.append(preview)
        config_yaml = dataset_config_path(path)
        with atomic_write(config_yaml) as tmp:
            tmp.write_text(OmegaConf.to_yaml(cfg, resolve=True))
        written.append(config_yaml)
        save_dataset(path, arrays, meta)  # last: the .npz appearing marks a complete dataset
    except BaseException:
        for f in written:
            f.unlink(missing_ok=True)
        raise
    episodes = int(arrays["episode"][-1]) + 1
    outcomes = np.bincount(arrays["outcome"][arrays["episode_end"]], minlength=4)
    cut = episodes - int(outcomes[1:].sum())  # the last episode, stopped by the sample count, has no outcome
    console.print(f"wrote [bold]{path}[/]: {c.samples} samples, {episodes} episodes "
                  f"({outcomes[1]} collisions, {outcomes[2]} target hits, {outcomes[3]} time-outs"
                  + (", the last cut short at samples=" + str(c.samples) if cut else "") + ") "
                  f"in {seconds:.1f} s ({c.samples / seconds:,.0f} samples/s); preview {preview}")
    return path
