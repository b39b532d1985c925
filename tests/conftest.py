"""Shared fixtures: the `srl` command run as a user runs it, typed room and robot configs composed by Hydra,
and real pybullet envs and worlds.

`make test` runs the suite on two pytest-xdist workers with ``--dist loadgroup``. A module- or session-scoped
fixture that runs `srl` (a dataset, encoders, a sweep) is built once per worker that uses it, so the tests
that share one carry the same ``@pytest.mark.xdist_group(name)`` and run on one worker; everything else is
spread freely. Tests that run the CLI through whole stages, sweeps or pipelines (more than a few seconds)
are marked ``@pytest.mark.slow``; `make test-fast` leaves them out.
"""

from __future__ import annotations

import copy
import os
import subprocess
import sys
import tempfile
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

import pytest

from srlcli.cli import COMMANDS
from srlcli.config import load_robot, load_room
from srlcli.schema import EnvConfig, RobotConfig
from srlcli.sim.env import NavigationEnv
from srlcli.sim.world import World


def ok(proc: subprocess.CompletedProcess) -> subprocess.CompletedProcess:
    """Returns a finished `srl` run after asserting it exited 0 (its stderr as the message otherwise)."""
    assert proc.returncode == 0, proc.stderr
    return proc


def refused(proc: subprocess.CompletedProcess, needle: str) -> str:
    """Returns the one line a refused `srl` run printed, after asserting exit 2, one line, and ``needle`` in it."""
    assert proc.returncode == 2, proc.stderr
    line = proc.stderr.strip()
    assert "\n" not in line and needle in line, line
    return line


# What a warm `srl` has imported before it is forked (see SrlRunner): the CLI, every command's module (named
# as the command: train-rl is srlcli.train_rl), the end of a multirun, Hydra.
# torch._dynamo: what Adam's first step imports (about 2.5 s in every process that trains); the Agg backend:
# every figure's
WARM_MODULES = ["srlcli.cli", *(f"srlcli.{name.replace('-', '_')}" for name in COMMANDS), "srlcli.multirun", "hydra",
                "torch._dynamo", "matplotlib.backends.backend_agg"]


def _run_warm(args: list[str], cwd: str, out: str, err: str) -> None:
    """A forked `srl`: its stdout and stderr are the files ``out`` and ``err`` (file descriptors 1 and 2, so
    what C code prints goes there too), its working directory ``cwd``; it exits with main()'s code, as the
    `srl` entry point does (``sys.exit(main())``)."""
    os.dup2(os.open(out, os.O_WRONLY | os.O_CREAT | os.O_TRUNC), 1)
    os.dup2(os.open(err, os.O_WRONLY | os.O_CREAT | os.O_TRUNC), 2)
    os.chdir(cwd)
    from srlcli.cli import main

    try:
        code = main(args)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    except BaseException:  # what the interpreter would do with an uncaught exception
        import traceback

        traceback.print_exc()
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


class SrlRunner:
    """``srl(*args, cwd=path)`` runs the `srl` command in ``cwd`` and returns the finished process (exit code,
    stdout and stderr as text); ``srl.start(*args, cwd=path, **popen)`` returns the installed `srl` command still
    running, for tests that signal or kill it.

    A run is a process of its own with the entry point's ``main(args)`` and exit code, forked from a server
    that has imported the stage modules once (multiprocessing's forkserver: it has run no torch or Hydra code,
    so nothing is inherited but the imports). That saves the second or so that each new interpreter spends on
    importing torch, pybullet and Hydra, across the suite's two hundred `srl` runs. A run given ``env``
    variables, or every run where SRL_TEST_SUBPROCESS=1, starts the installed `srl` executable instead."""

    executable = str(Path(sys.executable).parent / "srl")  # the venv's entry point, whatever PATH says

    def __init__(self) -> None:
        self._warm = None

    def __call__(self, *args: str, cwd: Path, timeout: float = 600,
                 env: Mapping[str, str] | None = None) -> subprocess.CompletedProcess:
        """Returns the finished `srl *args`; ``env`` adds variables to the process's environment.

        The timeout (s) only stops a hung run: a whole tiny sweep takes about a minute on a quiet machine,
        several on a busy one with both workers running.
        """
        if env is not None or os.environ.get("SRL_TEST_SUBPROCESS") == "1":
            return subprocess.run([self.executable, *args], cwd=cwd, capture_output=True, text=True,
                                  timeout=timeout, env=None if env is None else {**os.environ, **env})
        return self._forked(list(args), Path(cwd), timeout)

    def _forked(self, args: list[str], cwd: Path, timeout: float) -> subprocess.CompletedProcess:
        if self._warm is None:
            import multiprocessing

            self._warm = multiprocessing.get_context("forkserver")
            self._warm.set_forkserver_preload(WARM_MODULES)
        with tempfile.TemporaryDirectory(prefix="srl-run-") as folder:
            out, err = os.path.join(folder, "stdout"), os.path.join(folder, "stderr")
            proc = self._warm.Process(target=_run_warm, args=(args, str(cwd.resolve()), out, err))
            proc.start()
            proc.join(timeout)
            if proc.is_alive():
                proc.kill()
                proc.join()
                raise subprocess.TimeoutExpired(["srl", *args], timeout)
            stdout, stderr = (Path(f).read_text() if os.path.exists(f) else "" for f in (out, err))
        return subprocess.CompletedProcess(["srl", *args], proc.exitcode, stdout, stderr)

    def start(self, *args: str, cwd: Path, **popen: Any) -> subprocess.Popen:
        """Returns `srl *args` started in ``cwd``; ``popen`` goes to subprocess.Popen (pipes, sessions)."""
        return subprocess.Popen([self.executable, *args], cwd=cwd, **popen)


@pytest.fixture(scope="session")
def srl() -> SrlRunner:
    """The `srl` command: ``srl("collect", "samples=300", cwd=tmp_path).returncode == 0``."""
    return SrlRunner()


@pytest.fixture(scope="session")
def dataset_workspace(tmp_path_factory, srl) -> Path:
    """A folder with a real 800-sample small-square dataset, as `srl collect` writes it: test_train_srl and
    test_precision train encoders in it (both files in xdist_group "dataset_workspace")."""
    cwd = tmp_path_factory.mktemp("train_srl")
    proc = srl("collect", "samples=800", "preview_frames=2", cwd=cwd)
    assert proc.returncode == 0, proc.stderr
    return cwd


@pytest.fixture(scope="session")
def room() -> Callable[..., EnvConfig]:
    """``room(name, *overrides)`` returns conf/env/<name>.yaml composed with overrides (``"max_steps=3"``)."""
    cache: dict[tuple[str, tuple[str, ...]], EnvConfig] = {}

    def _room(name: str, *overrides: str) -> EnvConfig:
        key = (name, overrides)
        if key not in cache:
            cache[key] = load_room(name, list(overrides))
        return copy.deepcopy(cache[key])  # tests may change a config without leaking into others

    return _room


@pytest.fixture(scope="session")
def robot() -> Callable[..., RobotConfig]:
    """``robot(*overrides)`` returns conf/robot/waffle_pi.yaml composed with overrides (``"drive=wheels"``)."""
    cache: dict[tuple[str, ...], RobotConfig] = {}

    def _robot(*overrides: str) -> RobotConfig:
        if overrides not in cache:
            cache[overrides] = load_robot("waffle_pi", list(overrides))
        return copy.deepcopy(cache[overrides])

    return _robot


@pytest.fixture
def make_env(room, robot) -> Iterator[Callable[..., NavigationEnv]]:
    """``make_env(name="small_square", room_overrides=(), robot_overrides=())`` -> NavigationEnv, closed after."""
    envs: list[NavigationEnv] = []

    def _make(name: str = "small_square", room_overrides=(), robot_overrides=(),
              render_mode: str | None = None) -> NavigationEnv:
        env = NavigationEnv(room(name, *room_overrides), robot(*robot_overrides), render_mode=render_mode)
        envs.append(env)
        return env

    yield _make
    for env in envs:
        env.close()


@pytest.fixture
def make_world(room, robot) -> Iterator[Callable[..., World]]:
    """``make_world(name="small_square", room_overrides=(), robot_overrides=())`` -> World, closed after."""
    worlds: list[World] = []

    def _make(name: str = "small_square", room_overrides=(), robot_overrides=()) -> World:
        world = World(room(name, *room_overrides), robot(*robot_overrides))
        worlds.append(world)
        return world

    yield _make
    for world in worlds:
        world.close()
