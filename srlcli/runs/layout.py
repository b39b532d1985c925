"""A run's folder and file names: the one place that builds or reads a run's name.

Layout under out_root: ``<env>/data/<name>.npz`` (a dataset), ``<env>/srl/<priors>-<encoder>-seed<n>/`` (an
SRL run), ``<env>/rl/<state tag>-target<t>-seed<n>/`` (an RL run), and a multirun's folder of job folders
``<n>/job.json``. The configs name their default runs through the resolvers registered here
(``${srl_run:...}``, ``${rl_run:...}``), so a name is built in this module and nowhere else.
"""

from __future__ import annotations

from pathlib import Path

from omegaconf import OmegaConf


def srl_run_name(priors: str, encoder: str, seed: int) -> str:
    """An SRL run's default name: <priors>-<encoder>-seed<n> (``set3-early_fusion-seed0``)."""
    return f"{priors}-{encoder}-seed{seed}"


def rl_run_name(tag: str, target: int, seed: int, learner: str = "ddpg", learner_seed: int | None = None) -> str:
    """An RL run's default name: <state tag>-target<t>-seed<n> (``gt-target0-seed0``) under the thesis's DDPG,
    <state tag>-<learner>-target<t>-seed<n> under another (``gt-sac-target0-seed0``, ``rl=sac``); a learner
    seed other than the run's seed adds -rl<k> (``set3-early_fusion-target0-seed2-rl1``: encoder seed 2,
    learner seed 1)."""
    name = f"{tag}-target{target}-seed{seed}" if learner == "ddpg" else f"{tag}-{learner}-target{target}-seed{seed}"
    return name if learner_seed is None or int(learner_seed) == seed else f"{name}-rl{int(learner_seed)}"


def learner_seed(seed: int, rl_seed: int | None) -> int:
    """The seed the learner runs with: ``rl.seed``, or the run's seed where it is null."""
    return seed if rl_seed is None else int(rl_seed)


def beside_run_name(beside: str, seed: int) -> str:
    """The SRL run that ``state.beside=<beside>`` reads: <beside>-seed<n> (``set3-early_fusion-seed0``)."""
    return f"{beside}-seed{seed}"


def rl_run_on(srl_run: str, target: int) -> str:
    """The default RL run on an SRL run's encoder: <priors>-<encoder>-seed<n> -> <...>-target<t>-seed<n>; a run
    named otherwise gets <name>-target<t>."""
    head, sep, seed = srl_run.rpartition("-seed")
    return f"{head}-target{target}-seed{seed}" if sep and seed.isdigit() else f"{srl_run}-target{target}"


def compare_run_name(sweep: str, target: int, seed: int) -> str:
    """The `srl compare` folder a multirun writes for one room target and seed: <sweep>-target<t>-seed<n>."""
    return f"{sweep}-target{target}-seed{seed}"


def register_resolvers() -> None:
    """Registers ``${srl_run:priors,encoder,seed}``, ``${rl_run:tag,target,seed,learner,learner_seed}`` and
    ``${job_num:num,offset}`` (a multirun's job folder after the folders an earlier multirun left there)."""
    for name, fn in (("srl_run", lambda p, e, s: srl_run_name(p, e, int(s))),
                     ("rl_run", lambda t, g, s, learner="ddpg", k=None: rl_run_name(t, int(g), int(s), learner, k)),
                     ("job_num", lambda n, k: str(int(n) + int(k)))):
        if not OmegaConf.has_resolver(name):
            OmegaConf.register_new_resolver(name, fn)


# Registered on import: a sweep job in another process (joblib) resolves its config without the CLI's set-up.
register_resolvers()


def env_dir(out_root: str | Path, env_name: str) -> Path:
    return Path(out_root) / env_name


def dataset_path(out_root: str | Path, env_name: str, name: str) -> Path:
    """outputs/<env>/data/<name>.npz"""
    return env_dir(out_root, env_name) / "data" / f"{name}.npz"


def dataset_config_path(dataset: Path) -> Path:
    """The resolved config written beside a dataset: <name>.yaml."""
    return dataset.with_suffix(".yaml")


def dataset_preview_path(dataset: Path) -> Path:
    """The preview figure written beside a dataset: <name>.preview.png."""
    return dataset.with_suffix(".preview.png")


def srl_run_dir(out_root: str | Path, env_name: str, run: str) -> Path:
    """outputs/<env>/srl/<run>/ : encoder.pt, losses.csv, states.npz, config.yaml, losses.png"""
    return env_dir(out_root, env_name) / "srl" / run


SRL_FILES = {"encoder": "encoder.pt", "losses": "losses.csv", "states": "states.npz", "config": "config.yaml",
             "losses_plot": "losses.png", "train_state": "train_state.pt"}  # train_state: while it trains


def rl_run_dir(out_root: str | Path, env_name: str, run: str) -> Path:
    """outputs/<env>/rl/<run>/ : episodes.csv, episodes.png, trajectories.npz, actor.pt, critic.pt, config.yaml"""
    return env_dir(out_root, env_name) / "rl" / run


RL_FILES = {"episodes": "episodes.csv", "trajectories": "trajectories.npz", "actor": "actor.pt",
            "critic": "critic.pt", "config": "config.yaml", "checkpoint": "checkpoint.pt",
            "episodes_plot": "episodes.png", "evaluation": "evaluation.csv"}


def tracked_run_name(out_root: str | Path, run_dir: Path) -> str:
    """Returns the name a run has in an experiment tracker: its folder under out_root, as
    ``<env>/srl/<run>`` or ``<env>/rl/<run>``, so the tracker and the folder name it alike."""
    return Path(run_dir).relative_to(Path(out_root)).as_posix()


# A multirun's folder (hydra.sweep.dir): <n>/job.json per job and sweep.json for the whole multirun.
SWEEP_FILES = {"job": "job.json", "sweep": "sweep.json", "lock": ".sweep.lock"}


def sweep_job_dirs(sweep_dir: Path) -> list[Path]:
    """The job folders of a multirun (<sweep>/<n>/), in job order, with a record or not (still running)."""
    return sorted((p for p in Path(sweep_dir).iterdir() if p.is_dir() and p.name.isdigit()),
                  key=lambda p: int(p.name)) if Path(sweep_dir).is_dir() else []



def compare_dir(out_root: str | Path, env_name: str, name: str) -> Path:
    """outputs/<env>/compare/<name>/ : the SRL runs of one room side by side (srl compare)"""
    return env_dir(out_root, env_name) / "compare" / name


def calibrate_dir(out_root: str | Path, env_name: str, name: str) -> Path:
    """outputs/<env>/calibrate/<name>/ : calibration.md, calibration.csv, episode_lengths.png, runs/"""
    return env_dir(out_root, env_name) / "calibrate" / name


CALIBRATE_FILES = {"markdown": "calibration.md", "rows": "calibration.csv", "lengths": "episode_lengths.png",
                   "runs": "runs"}


def report_dir(out_root: str | Path, name: str) -> Path:
    """outputs/report/<name>/ : report.md, report.csv, improvement.csv, hits.png, rewards_<env>_target<t>.png"""
    return Path(out_root) / "report" / name


REPORT_FILES = {"markdown": "report.md", "rows": "report.csv", "improvement": "improvement.csv",
                "hits": "hits.png", "tasks": "tasks.csv", "probes": "probes.csv",
                "probe_figure": "probes.png"}


