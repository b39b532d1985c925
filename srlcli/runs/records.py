"""A sweep job's record and the archive of finished runs.

A multirun's folder holds one folder per job, ``<n>/job.json``, and ``sweep.json``, the list of the multiruns
that wrote into it. Records are append-only: a multirun into a folder that holds records numbers its jobs after
them (``${job_num:...}``) and never deletes or rewrites one, and two multiruns never write into one folder at
once (``sweep_lock``). A record names its run by identity (the digest of the job's whole config less what
cannot change a number, the seed recorded beside it), carries that config, its provenance (commit, machine,
package versions, numerics version) and the SHA-256 of every artefact it was made from, so that a report reads
exactly those versions.

The archive (``results/`` in the repository) holds one gzip'd JSON file per finished run, self-contained:
the record, the per-episode table, the SRL losses per epoch and the evaluate metrics; no weights, no
trajectories. ``srl report archive=[...]`` reads it as it reads sweep folders.
"""

from __future__ import annotations

import gzip
import io
import json
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pandas as pd
from omegaconf import DictConfig, open_dict

from srlcli.errors import ArtefactError, SrlError
from srlcli.files import atomic_write, file_sha256, release_lock, take_lock
from srlcli.runs.identity import config_identity, identity_digest
from srlcli.runs.layout import RL_FILES, SRL_FILES, SWEEP_FILES, sweep_job_dirs

ARCHIVE_FORMAT = 1
ARCHIVE_SUFFIX = ".json.gz"
ARCHIVE_RUN_LIMIT_BYTES = 100_000
ARCHIVE_TOTAL_LIMIT_BYTES = 50_000_000
# Keys of a sweep job's config that cannot change a number: where it writes, where it reports, whether it may
# replace or continue files, what an optimiser reads, which archive it reads and adds to, Hydra's own node; the
# seed is recorded beside the identity.
NOT_IDENTITY = ("hydra", "logger", "out_root", "overwrite", "resume", "objective", "seed", "plot", "archive_to")
# Stage keys of a sweep job that say how often to save or how much to draw, not what is computed.
NOT_IDENTITY_STAGE_KEYS = (("collect", "preview_frames"), ("train_rl", "checkpoint_every"), ("collect", "overwrite"),
                           ("train_srl", "overwrite"), ("train_srl", "resume"), ("train_rl", "overwrite"),
                           ("train_rl", "resume"))
# Parts of a sweep job's config that a ground-truth run never reads (no dataset, no encoder).
LEARNED_ONLY = ("priors", "encoder", "collect", "train_srl", "dataset")
# A job's status where the archive it was given (srl sweep -m ... archive_to=results/<name>) held its run: it
# ran nothing; beside "ok", "failed" and "running".
ARCHIVED = "archived"
REQUIRED = ("env", "target", "state", "seed", "status", "identity", "config", "provenance")
METRICS_FILE = "metrics.json"


def job_identity(cfg: DictConfig, stages: list[str], ground_truth: bool) -> tuple[dict[str, Any], str]:
    """A sweep job's identity (its config less ``NOT_IDENTITY``, with the stages it runs that make numbers, and
    without the groups a ground-truth run never reads) and its digest."""
    unseeded = cfg.copy()
    with open_dict(unseeded):  # values the seed names (run folders: ...-seed<n>) are no part of the identity
        unseeded.seed = 0
    identity = config_identity(unseeded, NOT_IDENTITY)
    if isinstance(identity.get("rl"), dict):  # the learner's seed, like the run's, is recorded beside (rl_seed)
        identity["rl"].pop("seed", None)
    identity["stages"] = [s for s in stages if s != "plot"]  # figures change no number
    identity = _without_stage_keys(identity)
    if ground_truth:
        for key in LEARNED_ONLY:
            identity.pop(key, None)
    return identity, identity_digest(identity)


def _without_stage_keys(identity: dict[str, Any]) -> dict[str, Any]:
    out = dict(identity)
    for node, key in NOT_IDENTITY_STAGE_KEYS:
        if isinstance(out.get(node), dict):
            out[node] = {k: v for k, v in out[node].items() if k != key}
    return out


def under_todays_identity(record: dict[str, Any]) -> dict[str, Any]:
    """The record with its identity by today's rules: a stage key since known to change no number (a job run with
    ``+train_rl.resume=true``) leaves its config and its digest, so the run counts with the runs it equals. For
    every record without such a key this is the record as it was."""
    config = _without_stage_keys(record["config"])
    if config == record["config"]:
        return record
    return {**record, "config": config, "identity": identity_digest(config)}


def record_learner_seed(record: dict[str, Any]) -> int:
    """The learner seed a job ran with (``rl.seed``): recorded as ``rl_seed``, the run's seed in records made
    before it had one of its own."""
    return int(record.get("rl_seed", record["seed"]))


def job_label(record: dict[str, Any]) -> str:
    """A sweep job's label in messages: env/state/target<t>/seed<n>, with /rl<k> where the learner seed k
    differs from the run's seed."""
    rl_seed = record_learner_seed(record)
    return (f"{record['env']}/{record['state']}/target{record['target']}/seed{record['seed']}"
            + (f"/rl{rl_seed}" if rl_seed != record["seed"] else ""))


def reason(exc: BaseException, limit: int = 300) -> str:
    """An error as a record's one-line reason: the message's first line, with the exception's type where it
    is not bad input (SrlError), at most ``limit`` characters."""
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    text = text if isinstance(exc, SrlError) else f"{type(exc).__name__}: {text}"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def seeds_suffix(record: dict[str, Any]) -> str:
    """seed<n>, with -rl<k> where the learner seed k differs from the run's seed n."""
    k = record_learner_seed(record)
    return f"seed{record['seed']}" + (f"-rl{k}" if k != record["seed"] else "")


def run_key(record: dict[str, Any]) -> str:
    """A run as a report counts it, once: <identity>-v<numerics version>-seed<n>[-rl<k>]."""
    return f"{record['identity']}-v{record['provenance'].get('numerics_version')}-{seeds_suffix(record)}"


def each_run_once(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """``records`` with each finished run once (its first record, by ``run_key``): a multirun rerun into its own
    folder records the runs it found done again. Records of jobs that did not finish are all kept."""
    seen: set[str] = set()
    out = []
    for r in records:
        if r.get("status") == "ok":
            key = run_key(r)
            if key in seen:
                continue
            seen.add(key)
        out.append(r)
    return out


def run_artefacts(rl_run_dir: Path | None, srl_run_dir: Path | None) -> dict[str, dict[str, str]]:
    """The files a record was made from, each with its path and SHA-256: the RL run's episodes.csv and
    metrics.json, the SRL run's losses.csv and metrics.json, where they exist."""
    candidates = {}
    if rl_run_dir is not None:
        candidates.update(rl_episodes=rl_run_dir / RL_FILES["episodes"], rl_metrics=rl_run_dir / METRICS_FILE,
                          rl_evaluation=rl_run_dir / RL_FILES["evaluation"])
    if srl_run_dir is not None:
        candidates.update(srl_losses=srl_run_dir / SRL_FILES["losses"], srl_metrics=srl_run_dir / METRICS_FILE)
    return {k: {"path": str(p), "sha256": file_sha256(p)} for k, p in candidates.items() if p.exists()}


def checked_artefact(record: dict[str, Any], name: str) -> Path | None:
    """The path of the record's artefact ``name``, checked against its recorded SHA-256; None if the record names
    none. Raises ArtefactError naming the run when the file is gone or changed since the record was made."""
    entry = record.get("artefacts", {}).get(name)
    if entry is None:
        return None
    path = Path(entry["path"])
    where = f"job {record.get('job', '?')} of {record.get('sweep', '?')}"
    if not path.exists():
        raise ArtefactError(f"{path}, which {where} was made from, is gone; rerun that sweep job into a new folder")
    if file_sha256(path) != entry["sha256"]:
        raise ArtefactError(f"{path} changed since {where} recorded it (another run replaced it, e.g. with "
                            "overwrite=true); report the sweep that made the new run, or rerun this one")
    return path


def read_episodes(path: Path, episodes: int | None = None) -> pd.DataFrame:
    """An RL run's episodes.csv; raises ArtefactError naming the file when it is empty, truncated or malformed,
    or holds fewer rows than the ``episodes`` its config trains for."""
    try:
        frame = pd.read_csv(path)
    except (pd.errors.EmptyDataError, pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise ArtefactError(f"{path} is not a readable episodes table ({_first_line(exc)}); train the run again "
                            "with overwrite=true") from None
    missing = [c for c in ("episode", "reward", "steps", "outcome") if c not in frame]
    if missing or not len(frame):
        raise ArtefactError(f"{path} is {'missing ' + ', '.join(missing) if missing else 'empty'}: not an episodes "
                            "table of `srl train-rl`; train the run again with overwrite=true")
    if episodes is not None and len(frame) < episodes:
        raise ArtefactError(f"{path} holds {len(frame)} episodes but its run trains for {episodes}: it is "
                            "unfinished or cut; continue it with resume=true, or train it again")
    return frame


def read_json_object(path: Path, what: str, fix: str) -> dict[str, Any]:
    """A JSON file that must hold an object; raises ArtefactError naming the file and ``fix`` otherwise."""
    try:
        value = json.loads(Path(path).read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ArtefactError(f"{path} is not a readable {what} ({_first_line(exc)}); {fix}") from None
    if not isinstance(value, dict):
        raise ArtefactError(f"{path} is not a {what} (a JSON {type(value).__name__}, not an object); {fix}")
    return value


def read_job_record(path: Path) -> dict[str, Any]:
    """One job.json, checked for the fields a report reads; raises ArtefactError naming the file."""
    fix = f"rerun that sweep job into a new folder, or move {Path(path).parent} out of the sweep folder"
    record = read_json_object(path, "sweep job record", fix)
    missing = [k for k in REQUIRED if k not in record]
    if missing:
        raise ArtefactError(f"{path} lacks {', '.join(missing)}: not a job record of this srl; {fix}")
    return under_todays_identity(record)


def read_job_records(sweep_dir: Path, archived: bool = False) -> list[dict[str, Any]]:
    """Every job.json of a multirun folder, in job order, each with its job number (``job``) and folder
    (``sweep``); those of jobs that found their run in the archive and ran nothing (status ``ARCHIVED``) only
    with ``archived``: they are no runs of this folder, and no failures."""
    records = []
    for job in sweep_job_dirs(sweep_dir):
        path = job / SWEEP_FILES["job"]
        if path.exists():
            record = {**read_job_record(path), "job": int(job.name), "sweep": str(sweep_dir)}
            if archived or record.get("status") != ARCHIVED:
                records.append(record)
    return records


def write_job_record(job_dir: Path, record: dict[str, Any]) -> None:
    """Writes a job's record once; a folder that already holds one is an error (records are never rewritten)."""
    path = job_dir / SWEEP_FILES["job"]
    job_dir.mkdir(parents=True, exist_ok=True)
    if path.exists() and record.get("status") != "running":
        old = read_json_object(path, "sweep job record", "")
        if old.get("status") != "running":
            raise ArtefactError(f"{path} holds the record of an earlier job; give the multirun a new "
                                "hydra.sweep.dir, records are never rewritten")
    with atomic_write(path) as tmp:
        tmp.write_text(json.dumps(record, indent=2, sort_keys=False) + "\n")


def read_invocations(sweep_dir: Path) -> list[dict[str, Any]]:
    """The multiruns that wrote into a folder (sweep.json), oldest first: command, commit, machine, start, end,
    wall time and the job numbers each wrote; [] where there is no sweep.json."""
    path = Path(sweep_dir) / SWEEP_FILES["sweep"]
    if not path.exists():
        return []
    value = read_json_object(path, "sweep record", f"move {path} aside; the job records are read without it")
    runs = value.get("invocations")
    if not isinstance(runs, list) or not all(isinstance(r, dict) for r in runs):
        raise ArtefactError(f"{path} holds no list of invocations: not a sweep record of this srl; move it aside")
    return runs


def invocation_of(job: int, invocations: list[dict[str, Any]]) -> int | None:
    """The index of the multirun that wrote job number ``job``: the last one that started at or before it."""
    started = [i for i, inv in enumerate(invocations) if inv.get("first_job", 0) <= job]
    return started[-1] if started else None


def write_invocations(sweep_dir: Path, invocations: list[dict[str, Any]]) -> None:
    Path(sweep_dir).mkdir(parents=True, exist_ok=True)
    with atomic_write(Path(sweep_dir) / SWEEP_FILES["sweep"]) as tmp:
        tmp.write_text(json.dumps({"invocations": invocations}, indent=2) + "\n")


def next_job_number(sweep_dir: Path) -> int:
    """The first job number after every job folder already in ``sweep_dir`` (0 in a new folder)."""
    jobs = sweep_job_dirs(sweep_dir)
    return int(jobs[-1].name) + 1 if jobs else 0


@contextmanager
def sweep_lock(sweep_dir: Path) -> Iterator[None]:
    """Holds ``<sweep>/.sweep.lock`` for a multirun's life: a second multirun into the folder meanwhile is
    refused with ArtefactError (a POSIX advisory lock: released when the holder exits, even if killed)."""
    sweep_dir = Path(sweep_dir)
    path = sweep_dir / SWEEP_FILES["lock"]
    # its file goes when the multirun ends (open_locked says why that is safe)
    handle, _ = take_lock(path, False, f"another srl sweep is writing into {sweep_dir} right now; wait for it to "
                          "end, or give this one hydra.sweep.dir=<another folder>", f"the sweep folder {sweep_dir}",
                          "set hydra.sweep.dir=<a writable folder>")
    try:
        yield
    finally:
        release_lock(handle, path)


# ---- the archive ----

def archive_name(record: dict[str, Any]) -> str:
    """An archived run's file name: <env>-<identity digest>-seed<n>[-rl<k>].json.gz (one file per run)."""
    return f"{record['env']}-{record['identity']}-{seeds_suffix(record)}{ARCHIVE_SUFFIX}"


def archive_entry(record: dict[str, Any], invocation: dict[str, Any] | None) -> dict[str, Any]:
    """A finished job as the archive keeps it: the record (without machine-local paths), the multirun that made
    it, the episodes table and the SRL losses as columns, the evaluate metrics. Every file is read at the
    version the record names (checked_artefact)."""
    kept = {k: v for k, v in record.items() if k not in ("artefacts", "figures", "rl_run_dir", "srl_run_dir",
                                                          "traceback")}
    entry: dict[str, Any] = {"format": ARCHIVE_FORMAT, "record": kept,
                             "sweep": {"folder": record.get("sweep"), "job": record.get("job"),
                                       **({k: invocation.get(k) for k in ("command", "commit", "machine",
                                                                          "started", "wall_seconds")}
                                          if invocation else {})},
                             "sha256": {k: v["sha256"] for k, v in record.get("artefacts", {}).items()}}
    episodes = checked_artefact(record, "rl_episodes")
    if episodes is not None:
        frame = read_episodes(episodes, record["config"].get("rl", {}).get("episodes"))
        entry["episodes"] = _columns(frame)
    evaluation = checked_artefact(record, "rl_evaluation")
    if evaluation is not None:
        entry["evaluation"] = _columns(pd.read_csv(evaluation))
    losses = checked_artefact(record, "srl_losses")
    if losses is not None:
        entry["srl_losses"] = _columns(pd.read_csv(losses))
    for name in ("rl_metrics", "srl_metrics"):
        path = checked_artefact(record, name)
        if path is not None:
            entry[name] = read_json_object(path, "metrics file", "evaluate the run again")
    return entry


def _columns(frame: pd.DataFrame) -> dict[str, list]:
    """A table as {column: values}, NaN as null: ``pd.DataFrame(columns)`` gives it back."""
    return {c: [None if pd.isna(v) else v for v in frame[c].tolist()] for c in frame.columns}


def encode_entry(entry: dict[str, Any]) -> bytes:
    """An archive entry as gzip'd JSON, byte for byte the same for the same entry (no time stamp in the gzip
    header)."""
    text = json.dumps(entry, separators=(",", ":")).encode()  # in insertion order: a table's columns stay in theirs
    buffer = io.BytesIO()
    with gzip.GzipFile(fileobj=buffer, mode="wb", mtime=0, compresslevel=9) as f:
        f.write(text)
    return buffer.getvalue()


def decode_entry(data: bytes) -> dict[str, Any]:
    """An archive entry from its gzip'd JSON."""
    return json.loads(gzip.decompress(data))


def read_archive_entry(path: Path) -> dict[str, Any]:
    """One archived run; raises ArtefactError naming the file when it is not an archive entry of this srl."""
    try:
        entry = decode_entry(Path(path).read_bytes())
    except (OSError, EOFError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ArtefactError(f"{path} is not a readable archive entry ({_first_line(exc)}); restore it from git "
                            "(git checkout -- <file>)") from None
    if not isinstance(entry, dict) or entry.get("format") != ARCHIVE_FORMAT or "record" not in entry:
        raise ArtefactError(f"{path} is not an archive entry of format {ARCHIVE_FORMAT}; restore it from git")
    return {**entry, "record": under_todays_identity(entry["record"])}


def archive_files(folder: Path) -> list[Path]:
    """Every archived run under ``folder``, in name order."""
    return sorted(Path(folder).rglob(f"*{ARCHIVE_SUFFIX}"))


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__
