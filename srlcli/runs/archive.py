"""Adding to the archive (results/<collection>/, one file a finished run, append-only) and asking it which runs
it holds: for `srl archive`, which archives sweep folders after the fact, for `srl sweep -m ... archive_to=`,
which skips the jobs the archive holds and archives each of the others as it ends, and for the plan, which
costs only what the archive lacks. The entry's form is srlcli/runs/records.py's."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from srlcli import NUMERICS_VERSION
from srlcli.errors import ArtefactError, ConfigError
from srlcli.files import atomic_write, ensure_writable_dir
from srlcli.runs.records import (
    ARCHIVE_RUN_LIMIT_BYTES,
    ARCHIVE_TOTAL_LIMIT_BYTES,
    archive_entry,
    archive_files,
    archive_name,
    decode_entry,
    encode_entry,
    invocation_of,
    read_archive_entry,
    read_invocations,
)


def archive_collection(archive_to: str | None, job_dir: Path | None) -> Path | None:
    """The collection a multirun job (its folder ``job_dir``) reads and adds to (``archive_to``); None without
    one. Refused for a single run (``job_dir`` None), which keeps no job record to archive."""
    if archive_to is None:
        return None
    if job_dir is None:
        raise ConfigError(f"archive_to={archive_to} archives the jobs of a multirun: run `srl sweep -m ...`, or "
                          "leave archive_to out")
    return Path(archive_to)


def archived_run(folders: list[Path], record: dict[str, Any]) -> Path | None:
    """The entry of a job's run (``record``: its room, identity and seeds) in the first of ``folders`` that holds
    it made at this numerics version; None where none does."""
    for folder in folders:
        path = Path(folder) / archive_name(record)
        if path.exists() and read_archive_entry(path)["record"]["provenance"].get(
                "numerics_version") == NUMERICS_VERSION:
            return path
    return None


def encoded_entry(record: dict[str, Any], invocation: dict[str, Any] | None, what: str) -> bytes:
    """A finished job's archive entry as the bytes of its file; ArtefactError where it passes the size a run may
    take (``what`` names the job in the message)."""
    data = encode_entry(archive_entry(record, invocation))
    if len(data) > ARCHIVE_RUN_LIMIT_BYTES:
        raise ArtefactError(f"{what} archives to {len(data):,} bytes, over the {ARCHIVE_RUN_LIMIT_BYTES:,} a run "
                            "may take; nothing was written")
    return data


def add_to_archive(root: Path, entries: list[tuple[Path, bytes]], key: str) -> tuple[list[Path], list[Path]]:
    """Writes ``entries`` ((its path under ``root``/<collection>/, its bytes)), all of them checked before any is
    written: an entry whose file holds the run with other results is refused (the archive is append-only), as
    is an archive under ``root`` that would pass its total size. A run already there is kept as it is. Returns
    (the files written, the files kept). ``key`` is the command's key that names another collection."""
    for path, data in entries:
        if path.exists() and path.read_bytes() != data:
            old, new = read_archive_entry(path)["record"], decode_entry(data)["record"]
            if old.get("metrics") != new.get("metrics"):
                raise ArtefactError(f"{path} archives this run with other results; the archive is append-only: "
                                    f"give {key}=<another collection>, or remove that file on purpose")
    total = sum(p.stat().st_size for p in archive_files(root)) if Path(root).is_dir() else 0
    adding = sum(len(d) for p, d in entries if not p.exists())
    if total + adding > ARCHIVE_TOTAL_LIMIT_BYTES:
        raise ArtefactError(f"the archive under {root} would hold {(total + adding) / 1e6:.1f} MB, over its "
                            f"{ARCHIVE_TOTAL_LIMIT_BYTES / 1e6:.0f} MB; archive fewer runs")
    written, kept = [], []
    for path, data in entries:
        if path.exists():
            kept.append(path)
            continue
        ensure_writable_dir(path.parent)
        with atomic_write(path) as tmp:
            tmp.write_bytes(data)
        written.append(path)
    return written, kept


def archive_job(record: dict[str, Any], job_dir: Path, collection: Path) -> Path:
    """Archives a multirun job that has just finished (``record`` as its job.json holds it) into ``collection``
    (results/<name>), as `srl archive` of its sweep folder would: the entry's file."""
    sweep_dir = job_dir.parent
    relative = os.path.relpath(sweep_dir)  # as the person typed it, not this machine's absolute path
    shown = relative if not relative.startswith("..") else str(sweep_dir)
    job = int(job_dir.name)
    invocations = read_invocations(sweep_dir)
    i = invocation_of(job, invocations)
    full = {**record, "job": job, "sweep": shown}
    data = encoded_entry(full, None if i is None else invocations[i], f"job {job} of {shown}")
    path = collection / archive_name(full)
    add_to_archive(collection.parent, [(path, data)], "archive_to")
    return path
