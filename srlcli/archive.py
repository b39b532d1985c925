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
from srlcli.runs.archive import add_to_archive, encoded_entry
from srlcli.runs.records import ARCHIVED, archive_name, invocation_of, read_invocations, read_job_records
from srlcli.schema import ArchiveConfig, to_object, validate_archive


def run(cfg: DictConfig) -> StageResult:
    """Archives every finished job of the sweep folders; returns the archive folder as the run, with metrics
    {"written": [...], "kept": [...]}."""
    c: ArchiveConfig = to_object(cfg, ArchiveConfig)
    validate_archive(c)
    console = stderr_console()
    into = Path(c.root) / c.name
    entries: list[tuple[Path, bytes]] = []
    left_out, elsewhere = 0, 0
    for folder in c.sweeps:
        records = read_job_records(Path(folder), archived=True)
        if not records:
            raise ArtefactError(f"no job records in {folder}; give the folder of an `srl sweep -m` run")
        invocations = read_invocations(Path(folder))
        for r in records:
            if r.get("status") == ARCHIVED:  # not run there: its run was in the archive already (archive_to=)
                elsewhere += 1
                continue
            if r.get("status") != "ok":  # a failed job made no run to keep; its sweep folder keeps its reason
                left_out += 1
                continue
            i = invocation_of(r["job"], invocations)
            data = encoded_entry(r, None if i is None else invocations[i], f"job {r['job']} of {folder}")
            entries.append((into / archive_name(r), data))
    written, kept = add_to_archive(Path(c.root), entries, "name")
    console.print(f"archived into [bold]{into}[/]: {len(written)} runs written, {len(kept)} already there "
                  f"({sum(len(d) for _, d in entries) / 1e3:.0f} kB for {len(entries)} runs)"
                  + (f"; {left_out} failed jobs left out" if left_out else "")
                  + (f"; {elsewhere} jobs found their runs archived already and ran nothing" if elsewhere else ""))
    return StageResult("archive", run=into, metrics={"written": written, "kept": kept},
                       files=tuple(written))

