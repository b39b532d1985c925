"""A real single-node Slurm on this machine, for tests: Debian's munge and slurm-wlm daemons (munged,
slurmctld, slurmd) started as child processes with their config, key, state and logs in one folder, and
stopped with everything they spawned.

``SlurmCluster.start(folder)`` returns the running cluster; ``cluster.env`` is what a client (sinfo, sbatch,
a submitit launcher) needs in its environment; ``cluster.stop()`` cancels what is still queued, ends every
process the cluster started and returns the ones that would not end (none, when all went well).
"""

from __future__ import annotations

import contextlib
import os
import secrets
import shutil
import signal
import socket
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

DAEMONS = ("munged", "slurmctld", "slurmd")
PARTITION = "srltest"


def slurm_installed() -> bool:
    """Returns whether the three daemons and the clients the tests call are on PATH (or in /usr/sbin)."""
    return all(_which(name) for name in (*DAEMONS, "sinfo", "sbatch", "scancel", "squeue"))


def _which(name: str) -> str | None:
    return shutil.which(name) or shutil.which(name, path="/usr/sbin:/sbin")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def slurm_conf(folder: Path, host: str, cpus: int, real_memory_mb: int) -> str:
    """The slurm.conf of a one-node cluster whose every file lies in ``folder``: the node ``host`` with ``cpus``
    CPUs and ``real_memory_mb`` of memory (taken as configured, whatever the machine has: config_overrides),
    scheduled per CPU, no cgroups, no accounting."""
    return "\n".join([
        "ClusterName=srltest",
        f"SlurmctldHost={host}(127.0.0.1)",
        f"SlurmctldPort={_free_port()}",
        f"SlurmdPort={_free_port()}",
        "AuthType=auth/munge",
        "CredType=cred/munge",
        f"AuthInfo=socket={folder / 'munge.socket'}",
        "SlurmUser=root",
        "SlurmdUser=root",
        f"StateSaveLocation={folder / 'state'}",
        f"SlurmdSpoolDir={folder / 'spool'}",
        f"SlurmctldPidFile={folder / 'slurmctld.pid'}",
        f"SlurmdPidFile={folder / 'slurmd.pid'}",
        f"SlurmctldLogFile={folder / 'slurmctld.log'}",
        f"SlurmdLogFile={folder / 'slurmd.log'}",
        "ProctrackType=proctrack/linuxproc",
        "TaskPlugin=task/none",
        "JobAcctGatherType=jobacct_gather/none",
        "AccountingStorageType=accounting_storage/none",
        "JobCompType=jobcomp/none",
        "SchedulerType=sched/builtin",
        "SelectType=select/cons_tres",
        "SelectTypeParameters=CR_CPU",
        "SlurmdParameters=config_overrides",
        "ReturnToService=2",
        "MpiDefault=none",
        "MailProg=/bin/true",
        f"NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} RealMemory={real_memory_mb} State=UNKNOWN",
        f"PartitionName={PARTITION} Nodes={host} Default=YES MaxTime=INFINITE State=UP",
        "",
    ])


@dataclass
class SlurmCluster:
    """A running one-node Slurm: its folder (slurm.conf, munge key and socket, state, logs), the daemons'
    processes and the partition its node is in."""

    folder: Path
    host: str
    daemons: dict[str, subprocess.Popen] = field(default_factory=dict)
    partition: str = PARTITION

    @property
    def conf(self) -> Path:
        return self.folder / "slurm.conf"

    @property
    def env(self) -> dict[str, str]:
        """What a Slurm client needs in its environment to talk to this cluster."""
        return {"SLURM_CONF": str(self.conf)}

    @classmethod
    def start(cls, folder: Path, cpus: int = 2, real_memory_mb: int = 8192, timeout_s: float = 60) -> SlurmCluster:
        """Returns the cluster once its node is idle in sinfo; raises RuntimeError with the daemons' logs when
        it is not within ``timeout_s`` (what was started is stopped first)."""
        folder = Path(folder)
        for sub in ("state", "spool"):
            (folder / sub).mkdir(parents=True, exist_ok=True)
        os.chmod(folder, 0o700)  # munged refuses a key or socket in a folder others may write to
        host = subprocess.run(["hostname", "-s"], capture_output=True, text=True, check=True).stdout.strip()
        cluster = cls(folder, host)
        cluster.conf.write_text(slurm_conf(folder, host, cpus, real_memory_mb))
        key = folder / "munge.key"
        key.write_bytes(secrets.token_bytes(1024))
        key.chmod(0o400)
        try:
            cluster._spawn("munged", "--foreground", "--force", f"--key-file={key}",
                           f"--socket={folder / 'munge.socket'}", f"--pid-file={folder / 'munged.pid'}",
                           f"--log-file={folder / 'munged.log'}", f"--seed-file={folder / 'munged.seed'}")
            cluster._wait(lambda: (folder / "munge.socket").exists(), timeout_s, "munged to open its socket")
            cluster._spawn("slurmctld", "-D", "-f", str(cluster.conf))
            cluster._spawn("slurmd", "-D", "-f", str(cluster.conf))
            cluster._wait(cluster._node_idle, timeout_s, f"the node {host} to be idle in sinfo")
        except BaseException:
            cluster.stop()
            raise
        return cluster

    def _spawn(self, name: str, *args: str) -> None:
        log = open(self.folder / f"{name}.out", "w")
        with log:  # the child keeps its own copy of the descriptor
            self.daemons[name] = subprocess.Popen([_which(name) or name, *args], stdout=log,
                                                  stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                                  env={**os.environ, **self.env}, start_new_session=True)

    def _node_idle(self) -> bool:
        proc = self.client("sinfo", "-h", "-N", "-o", "%T")
        return proc.returncode == 0 and proc.stdout.strip() == "idle"

    def _wait(self, ready, timeout_s: float, what: str) -> None:
        deadline = time.monotonic() + timeout_s
        while not ready():
            dead = {n: p.returncode for n, p in self.daemons.items() if p.poll() is not None}
            if dead or time.monotonic() > deadline:
                why = f"{', '.join(f'{n} exited {c}' for n, c in dead.items())}" if dead else f"{timeout_s:.0f} s"
                raise RuntimeError(f"the test Slurm did not come up waiting for {what} ({why}):\n{self.logs()}")
            time.sleep(0.5)

    def client(self, *args: str, timeout_s: float = 30) -> subprocess.CompletedProcess:
        """Returns the finished Slurm client command ``args`` (sinfo, squeue, scancel) run against this cluster."""
        return subprocess.run([_which(args[0]) or args[0], *args[1:]], capture_output=True, text=True,
                              timeout=timeout_s, env={**os.environ, **self.env})

    def logs(self, lines: int = 20) -> str:
        """The last ``lines`` of each daemon's log, for a failure's message."""
        out = []
        for path in sorted(self.folder.glob("*.log")) + sorted(self.folder.glob("*.out")):
            out.append(f"--- {path}\n" + "\n".join(path.read_text(errors="replace").splitlines()[-lines:]))
        return "\n".join(out)

    def stop(self, timeout_s: float = 20) -> list[str]:
        """Cancels every job left in the queue, ends the daemons and every process they spawned (slurmstepd
        and the jobs' own), and returns 'pid cmdline' for each of them still alive after ``timeout_s``, and for
        any process whose command line names the cluster's folder."""
        if "slurmctld" in self.daemons and self.daemons["slurmctld"].poll() is None:
            self.client("scancel", f"--partition={self.partition}")
            deadline = time.monotonic() + timeout_s
            while time.monotonic() < deadline and self.client("squeue", "-h").stdout.strip():
                time.sleep(0.5)
        spawned = {pid: _start_time(pid) for p in self.daemons.values() for pid in _descendants(p.pid)}
        for name in reversed(DAEMONS):  # the node first, munged last: the others talk to it while they stop
            proc = self.daemons.get(name)
            if proc is not None and proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(timeout_s)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait(timeout_s)
        for pid, started in spawned.items():
            if _start_time(pid) == started:  # the same process, not a later one given its pid
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, signal.SIGKILL)
        time.sleep(0.2)
        ours = spawned.keys() | {p.pid for p in self.daemons.values()} | set(_naming(self.folder))
        return [line for pid in sorted(ours) if (line := _alive(pid))]


def _descendants(pid: int) -> set[int]:
    """The pids of every live process below ``pid`` (from /proc's parent links)."""
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            children.setdefault(int(fields[1]), []).append(int(entry.name))
    found, todo = set(), [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            if child not in found:
                found.add(child)
                todo.append(child)
    return found


def _start_time(pid: int) -> int | None:
    """A process's start time in clock ticks since boot (/proc/<pid>/stat), None once it is gone."""
    try:
        return int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[19])
    except (OSError, IndexError, ValueError):
        return None


def _naming(folder: Path) -> list[int]:
    """The pids of the processes whose command line names ``folder`` (the daemons name their config or key)."""
    needle = str(folder).encode()
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit() and int(entry.name) != os.getpid():
            try:
                if needle in (entry / "cmdline").read_bytes():
                    found.append(int(entry.name))
            except OSError:
                continue
    return found


def _alive(pid: int) -> str:
    """'pid cmdline' of a process that is running (not a zombie), or '' for one that has ended."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        cmdline = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""
    return "" if state in ("Z", "X") else f"{pid} {cmdline.strip()}"
