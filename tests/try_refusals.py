"""Every bad input the README promises to refuse, each given to a real `srl` in a folder of its own: each must
end in exit code 2, one line on stderr naming the problem and the fix, no traceback, and nothing written.

    .venv/bin/python tests/try_refusals.py            # every case, as the installed `srl` runs it
    .venv/bin/python tests/try_refusals.py full_disk  # the cases whose name holds a word

It prints a table of the cases and exits 1 if any fails; tests/test_refusals.py runs the same cases in the
suite. What each case must show:

- exit code 2;
- stderr: one line, ``srl <command>: ...``, holding the case's words and none of its forbidden ones, and no
  ``Traceback``. Where the bad input can only show during the work (a disk that fills while the dataset is
  written, a critic loss that blows up in training), the stage's progress lines may come before that line;
  in every other case the line is all there is, since the input is refused before any work;
- stdout: empty;
- nothing written: every file and folder under the case's folder is as it was before the run (a zero-byte
  lock file a killed run left behind may go: the next run takes it over and removes it). A case on a
  file system of its own (a read-only one, a full one) also finds that file system empty after the run.

A read-only folder and a full disk are real file systems: a tmpfs mounted read-only, or of 64 KiB, in a mount
namespace of the run's own (`unshare --mount`, with ``--map-root-user`` when not run as root), so the mount
goes when the run ends, whatever happens to it.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

SRL = str(Path(sys.executable).parent / "srl")  # the venv's entry point, whatever PATH says
Runner = Callable[[list[str], Path], subprocess.CompletedProcess]  # (args, cwd) -> the finished `srl args`

# The progress line of a stage at work when stderr is not a terminal (srlcli/progress.py, PlainProgress)
PROGRESS = re.compile(r"^[\w-]+( [^:]+)?: \d+/\d+ \S+ \(\d+ s")
KILLED = "killed_train_srl"  # a workspace with a dataset and killed train-srl runs (see make_killed_runs)


@dataclass(frozen=True)
class Case:
    name: str
    args: tuple[str, ...]  # srl's command line; "{port}" becomes a port nothing listens on
    needle: str  # what the one line must say
    forbidden: tuple[str, ...] = ()  # what it must not say (a fix that would lose the user's work)
    mount: tuple[str, str] | None = None  # (folder in the case's folder, tmpfs options): its own file system
    workspace: str | None = None  # the case's folder starts as a copy of this prepared one
    works_first: bool = False  # the input shows only during the work: progress lines may come first


CASES = [
    Case("misspelt_key", ("train-srl", "priors.wieghts.x=1"), "did you mean priors.weights?"),
    Case("critic_loss_blows_up",
         ("train-rl", "rl.lr_critic=100", "rl.episodes=4", "env.max_steps=40", "rl.batch_size=16"),
         "DDPG diverged: the critic loss reached", works_first=True),
    Case("target_in_wall_collect", ("collect", "env.targets=[[1.22,0.0]]"), "is inside env.walls[1]"),
    Case("target_in_wall_train_rl", ("train-rl", "env.targets=[[1.22,0.0]]"), "is inside env.walls[1]"),
    Case("inf_prior_weight", ("train-srl", "priors.weights.causality_continuous=inf"),
         "priors.weights.causality_continuous=inf is out of range: must be a finite number"),
    Case("inf_learning_rate", ("train-rl", "rl.lr_critic=inf"), "rl.lr_critic=inf is out of range: must be a finite"),
    Case("inf_reward_shaping", ("train-rl", "rl.reward.shaping=inf"),
         "rl.reward.shaping=inf is out of range: must be a finite"),
    Case("optuna_objective_against_direction",
         ("sweep", "-m", "hydra/sweeper=optuna", "+experiment=tune_weights", "objective=knn_mse"),
         "objective=knn_mse improves as it falls: use minimize"),
    Case("bogus_objective_single_run", ("sweep", "objective=bogus"), "objective='bogus' is out of range"),
    Case("archive_to_single_run", ("sweep", "state=gt", "archive_to=results/x"),
         "archive_to=results/x archives the jobs of a multirun"),
    Case("archive_to_optimiser", ("sweep", "state=gt", "archive_to=results/x", "objective=hits_last100"),
         "an optimising sweep needs every trial's value"),
    Case("empty_out_root", ("collect", "out_root="), "out_root='' is out of range"),
    Case("read_only_out_root", ("collect",), "Read-only file system", mount=("outputs", "ro,size=1m")),
    Case("full_disk", ("collect", "samples=300", "preview_frames=2"), "No space left on device",
         mount=("outputs", "size=64k"), works_first=True),
    Case("mlflow_store_read_only", ("train-rl", "logger=mlflow", "logger.tracking_uri=sqlite:///store/mlflow.db"),
         "logger=mlflow cannot write its tracking store sqlite:///store/mlflow.db", mount=("store", "ro,size=1m")),
    Case("mlflow_server_down", ("train-rl", "logger=mlflow", "logger.tracking_uri=http://127.0.0.1:{port}"),
         "cannot reach the tracking server at http://127.0.0.1:"),
    Case("mlflow_database_down",
         ("train-rl", "logger=mlflow", "logger.tracking_uri=postgresql://srl:x@127.0.0.1:{port}/mlflow"),
         "logger=mlflow cannot reach its tracking store"),
    Case("mlflow_database_down_sweep",  # refused before the job's collect, which reports to no tracker
         ("sweep", "logger=mlflow", "logger.tracking_uri=mysql://srl:x@127.0.0.1:{port}/mlflow"),
         "logger=mlflow cannot reach its tracking store"),
    Case("evaluate_killed_train_srl", ("evaluate",), "is incomplete (stopped after epoch",
         forbidden=("overwrite=true",), workspace=KILLED),
    Case("plot_killed_train_srl", ("plot",), "is incomplete (stopped after epoch",
         forbidden=("overwrite=true",), workspace=KILLED),
    Case("evaluate_killed_overwrite", ("evaluate", "what=srl", "seed=1"), "is incomplete (stopped after epoch",
         forbidden=("overwrite=true",), workspace=KILLED),
    Case("plot_killed_overwrite", ("plot", "what=srl", "seed=1"), "is incomplete (stopped after epoch",
         forbidden=("overwrite=true",), workspace=KILLED),
]


def real_srl(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    """The installed `srl args`, run in ``cwd``."""
    return subprocess.run([SRL, *args], cwd=cwd, capture_output=True, text=True, timeout=300)


# ---- the prepared workspace ----

TRAIN_SRL = ("train-srl", "priors.epochs=1000", "priors.batch_size=64")


class Started(Protocol):
    """An `srl` still running: ``alive()`` while it runs, ``kill()`` sends SIGKILL and waits for its end."""

    def alive(self) -> bool: ...

    def kill(self) -> None: ...


class StartedSrl:
    """The installed `srl args` started in ``cwd``, its output dropped."""

    def __init__(self, args: list[str], cwd: Path):
        self.proc = subprocess.Popen([SRL, *args], cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def alive(self) -> bool:
        return self.proc.poll() is None

    def kill(self) -> None:
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait()


def warm_srl(args: list[str], cwd: str) -> None:
    """`srl args` in ``cwd`` as a process forked from a server that has imported srl (the suite's forkserver,
    tests/conftest.py), its output dropped; it exits with main()'s code, as the entry point does."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    os.chdir(cwd)
    from srlcli.cli import main

    os._exit(main(args))


def make_killed_runs(folder: Path, run: Runner, start: Callable[[list[str], Path], Started] = StartedSrl) -> Path:
    """Fills ``folder`` with a 300-sample dataset and two train-srl runs killed (SIGKILL) after their first epoch:
    seed 0 trained from the start, seed 1 a finished run that ``overwrite=true`` was replacing. Returns it."""
    done = run(["collect", "samples=300", "preview_frames=2"], folder)
    assert done.returncode == 0, done.stderr
    done = run(["train-srl", "priors.epochs=1", "priors.batch_size=64", "seed=1"], folder)
    assert done.returncode == 0, done.stderr
    runs = folder / "outputs/small_square/srl"
    finished = (runs / "set3-early_fusion-seed1/encoder.pt").stat().st_mtime_ns
    started = [start([*TRAIN_SRL, *extra], folder) for extra in ((), ("seed=1", "overwrite=true"))]

    def first_epoch_done() -> bool:  # train_state.pt, then encoder.pt, after each epoch
        seed0, seed1 = runs / "set3-early_fusion-seed0", runs / "set3-early_fusion-seed1"
        return ((seed0 / "encoder.pt").exists() and (seed1 / "train_state.pt").exists()
                and (seed1 / "encoder.pt").stat().st_mtime_ns > finished)

    try:
        deadline = time.monotonic() + 240
        while not first_epoch_done():
            assert time.monotonic() < deadline and all(s.alive() for s in started), "train-srl did not train"
            time.sleep(0.05)
    finally:
        for s in started:
            s.kill()
    return folder


# ---- one case ----

@dataclass
class Outcome:
    case: Case
    code: int
    stderr: str
    problems: list[str]

    @property
    def ok(self) -> bool:
        return not self.problems


def snapshot(folder: Path) -> dict[str, tuple[int, int] | None]:
    """Every file (its size and mtime) and folder (None) under ``folder``, by relative path."""
    found: dict[str, tuple[int, int] | None] = {}
    for path in sorted(folder.rglob("*")):
        st = path.lstat()
        found[path.relative_to(folder).as_posix()] = None if path.is_dir() else (st.st_size, st.st_mtime_ns)
    return found


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run_case(case: Case, run: Runner, workspaces: dict[str, Path] | None = None) -> Outcome:
    """Runs ``case`` in a fresh folder (``run`` for an ordinary one, the installed `srl` in a mount namespace
    for one with a file system of its own) and checks what it printed and left."""
    with tempfile.TemporaryDirectory(prefix=f"refusal-{case.name}-") as tmp:
        folder = Path(tmp) / "case"
        if case.workspace:
            shutil.copytree(workspaces[case.workspace], folder, symlinks=True)
        else:
            folder.mkdir()
        port = free_port()
        args = [a.replace("{port}", str(port)) for a in case.args]
        listing = Path(tmp) / "listing"
        if case.mount:
            (folder / case.mount[0]).mkdir(exist_ok=True)
        before = snapshot(folder)
        proc = _in_own_file_system(args, folder, *case.mount, listing) if case.mount else run(args, folder)
        problems = _check(case, proc, before, snapshot(folder), listing if case.mount else None)
    return Outcome(case, proc.returncode, proc.stderr, problems)


def _in_own_file_system(args: list[str], cwd: Path, folder: str, options: str,
                        listing: Path) -> subprocess.CompletedProcess:
    """The installed `srl args` in ``cwd`` with a tmpfs (``options``) on ``cwd/folder``, in a mount namespace of
    its own; what is on the tmpfs when the run ends is listed into ``listing``."""
    script = ('opts=$1 dir=$2 listing=$3; shift 3; mount -t tmpfs -o "$opts" tmpfs "$dir" || exit 97; '
              '"$@"; rc=$?; find "$dir" -mindepth 1 > "$listing"; exit $rc')
    unshare = ["unshare", "--mount", *([] if os.geteuid() == 0 else ["--map-root-user"])]
    return subprocess.run([*unshare, "sh", "-c", script, "sh", options, folder, str(listing), SRL, *args],
                          cwd=cwd, capture_output=True, text=True, timeout=300)


def _check(case: Case, proc: subprocess.CompletedProcess, before: dict, after: dict,
           listing: Path | None) -> list[str]:
    problems = []
    if proc.returncode == 97 and listing is not None:
        return [f"could not mount a tmpfs here (run as root, or where user namespaces are allowed): "
                f"{proc.stderr.strip()}"]
    if proc.returncode != 2:
        problems.append(f"exit code {proc.returncode}, not 2")
    lines = proc.stderr.strip().splitlines()
    line = lines[-1] if lines else ""
    command = case.args[0]
    if not line.startswith(f"srl {command}: "):
        problems.append(f"the last line on stderr is not srl {command}'s: {line!r}")
    if case.needle not in line:
        problems.append(f"the line does not say {case.needle!r}")
    problems += [f"the line says {word!r}" for word in case.forbidden if word in line]
    others = [x for x in lines[:-1] if not (case.works_first and PROGRESS.match(x))]
    if others:
        problems.append(f"{len(others)} more line(s) on stderr, the first: {others[0]!r}")
    if "Traceback" in proc.stderr:
        problems.append("a traceback on stderr")
    if proc.stdout.strip():
        problems.append(f"stdout is not empty: {proc.stdout.strip().splitlines()[0]!r}")
    gone_locks = {p for p in before.keys() - after.keys() if Path(p).name.endswith(".lock")}
    changed = sorted(p for p in before.keys() | after.keys()
                     if before.get(p, "absent") != after.get(p, "absent") and p not in gone_locks)
    if changed:
        problems.append(f"{len(changed)} path(s) written or changed, the first: {changed[0]}")
    if listing is not None and listing.exists() and listing.read_text().strip():
        problems.append(f"left on its file system: {listing.read_text().split()[0]}")
    elif listing is not None and not listing.exists():
        problems.append("its file system was not listed after the run")
    return problems


# ---- the script ----

def main(words: list[str]) -> int:
    cases = [c for c in CASES if not words or any(w in c.name for w in words)]
    workspaces: dict[str, Path] = {}
    with tempfile.TemporaryDirectory(prefix="refusal-workspace-") as tmp:
        if any(c.workspace == KILLED for c in cases):
            print("preparing a dataset and two killed train-srl runs ...", file=sys.stderr, flush=True)
            workspaces[KILLED] = make_killed_runs(Path(tmp), real_srl)
        outcomes = []
        for case in cases:
            start = time.perf_counter()
            outcome = run_case(case, real_srl, workspaces)
            outcomes.append(outcome)
            print(f"{'ok  ' if outcome.ok else 'FAIL'} {case.name} ({time.perf_counter() - start:.1f} s)",
                  file=sys.stderr, flush=True)
    width = max(len(o.case.name) for o in outcomes)
    print(f"{'case':<{width}}  exit  result  the line (or what is wrong)")
    for o in outcomes:
        said = o.stderr.strip().splitlines()[-1] if o.stderr.strip() else ""
        print(f"{o.case.name:<{width}}  {o.code:>4}  {'ok' if o.ok else 'FAIL':<6}  "
              f"{said if o.ok else '; '.join(o.problems)}")
    failed = [o for o in outcomes if not o.ok]
    print(f"{len(outcomes) - len(failed)} of {len(outcomes)} cases refused as they should"
          + (f"; failed: {', '.join(o.case.name for o in failed)}" if failed else ""))
    return 1 if failed or not outcomes else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
