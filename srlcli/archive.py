"""srl archive: the finished runs of sweep folders into the repository's archive (results/<name>/), one
self-contained file per run: its record (identity, config, provenance, metrics), its episodes table, its SRL
losses per epoch and its evaluate metrics; no weights, no trajectories. Append-only: a run already archived is
kept, and one archived with other results is refused.
"""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig

from srlcli.errors import ArtefactError
from srlcli.outcome import StageResult
from srlcli.progress import stderr_console
from srlcli.runs import atomic_write, ensure_writable_dir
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
    read_job_records,
)
from srlcli.schema import ArchiveConfig, to_object, validate_archive


def run(cfg: DictConfig) -> StageResult:
    """Archives every finished job of the sweep folders; returns the archive folder as the run, with metrics
    {"written": [...], "kept": [...]}."""
    c: ArchiveConfig = to_object(cfg, ArchiveConfig)
    validate_archive(c)
    console = stderr_console()
    into = Path(c.root) / c.name
    entries: list[tuple[Path, bytes]] = []
    left_out = 0
    for folder in c.sweeps:
        records = read_job_records(Path(folder))
        if not records:
            raise ArtefactError(f"no job records in {folder}; give the folder of an `srl sweep -m` run")
        invocations = read_invocations(Path(folder))
        for r in records:
            if r.get("status") != "ok":  # a failed job made no run to keep; its sweep folder keeps its reason
                left_out += 1
                continue
            i = invocation_of(r["job"], invocations)
            data = encode_entry(archive_entry(r, None if i is None else invocations[i]))
            if len(data) > ARCHIVE_RUN_LIMIT_BYTES:
                raise ArtefactError(f"job {r['job']} of {folder} archives to {len(data):,} bytes, over the "
                                    f"{ARCHIVE_RUN_LIMIT_BYTES:,} a run may take; nothing was written")
            entries.append((into / archive_name(r), data))
    written, kept = [], []
    for path, data in entries:  # every entry checked before any is written
        if path.exists() and path.read_bytes() != data:
            old, new = read_archive_entry(path)["record"], decode_entry(data)["record"]
            if old.get("metrics") != new.get("metrics"):
                raise ArtefactError(f"{path} archives this run with other results; the archive is append-only: "
                                    "give name=<another collection>, or remove that file on purpose")
    total = sum(p.stat().st_size for p in archive_files(Path(c.root)))
    adding = sum(len(d) for p, d in entries if not p.exists())
    if total + adding > ARCHIVE_TOTAL_LIMIT_BYTES:
        raise ArtefactError(f"the archive under {c.root} would hold {(total + adding) / 1e6:.1f} MB, over its "
                            f"{ARCHIVE_TOTAL_LIMIT_BYTES / 1e6:.0f} MB; archive fewer runs")
    ensure_writable_dir(into)
    for path, data in entries:
        if path.exists():
            kept.append(path)
            continue
        with atomic_write(path) as tmp:
            tmp.write_bytes(data)
        written.append(path)
    console.print(f"archived into [bold]{into}[/]: {len(written)} runs written, {len(kept)} already there "
                  f"({sum(len(d) for _, d in entries) / 1e3:.0f} kB for {len(entries)} runs)"
                  + (f"; {left_out} failed jobs left out" if left_out else ""))
    return StageResult("archive", run=into, metrics={"written": written, "kept": kept},
                       files=tuple(written))

