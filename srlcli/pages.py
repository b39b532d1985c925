"""srl pages: every results page of the repository made again from the archive.

The manifest (results/pages.yaml) lists each page with the `srl report` arguments that make it from archive
folders, and the pages whose runs' records are lost (kept as they were measured, each saying so at its top, never
regenerated). ``check=true`` makes every page in a scratch folder and compares it, byte for byte (its markdown and
tables), with the committed one: what CI runs so that no page drifts from the records it names.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import yaml
from omegaconf import DictConfig, OmegaConf

from srlcli.config import compose_config
from srlcli.errors import ArtefactError
from srlcli.outcome import StageResult
from srlcli.progress import stderr_console
from srlcli.schema import PagesConfig, to_object
from srlcli.stages import run_stage

# The first line under the title of a page whose records are lost.
LOST_NOTE = ("**The records of this page are lost.** Its runs were made on machines whose `outputs/` no longer "
             "exist, before runs were archived: no number below can be re-derived, and none is in `results/`.")
COMPARED = (".md", ".csv")  # what check=true compares; it draws no figure (report figures=false)


def read_manifest(path: Path) -> dict[str, Any]:
    """The manifest: {"pages": [{"page", "report": [args]}], "lost": [page, ...]}; raises ArtefactError."""
    if not path.exists():
        raise ArtefactError(f"no page manifest at {path}; give manifest=<results/pages.yaml>")
    try:
        data = OmegaConf.to_container(OmegaConf.load(path))
    except (yaml.YAMLError, ValueError) as exc:
        raise ArtefactError(f"{path} is not readable YAML ({type(exc).__name__}: "
                            f"{str(exc).strip().splitlines()[0]}); fix the manifest") from None
    if not isinstance(data, dict) or not isinstance(data.get("pages", []), list):
        raise ArtefactError(f"{path} is no page manifest (a 'pages' list of page/report entries, a 'lost' list)")
    return {"pages": data.get("pages") or [], "lost": data.get("lost") or []}


def make_pages(manifest: dict[str, Any], figures: bool = True) -> list[Path]:
    """Runs each page's report in the working folder; returns the files each wrote (page and report folder).
    ``figures=False``: the reports draw no PNG (their markdown and tables are the same)."""
    written = []
    for entry in manifest["pages"]:
        args = list(entry["report"]) + ([] if figures else ["figures=false"])
        result = run_stage("report", compose_config("report", args))
        if result.failure is not None:
            raise result.failure
        written += [Path(entry["page"]), *sorted(Path(result.run).iterdir())]
    return written


def _lost_problems(root: Path, lost: list[str]) -> list[str]:
    problems = []
    for page in lost:
        lines = (root / page).read_text().splitlines() if (root / page).exists() else []
        if LOST_NOTE not in lines[:4]:
            problems.append(f"{page} is listed as lost but does not say so at its top")
    return problems


def check_pages(manifest: dict[str, Any], root: Path) -> list[str]:
    """Makes every page in a scratch folder (with ``root``'s archive) and returns what differs from ``root``'s
    committed pages, one line each; also every results page under docs/ that the manifest does not list."""
    listed = {e["page"] for e in manifest["pages"]} | set(manifest["lost"])
    present = {p.relative_to(root).as_posix() for p in [root / "docs" / "results.md",
                                                        *(root / "docs" / "results").glob("*.md")] if p.exists()}
    problems = [f"{p} is in no entry of the manifest" for p in sorted(present - listed)]
    problems += _lost_problems(root, manifest["lost"])
    here = Path.cwd()
    with tempfile.TemporaryDirectory(prefix="srl-pages-") as scratch:
        (Path(scratch) / "results").symlink_to((root / "results").resolve())
        os.chdir(scratch)
        try:
            made = make_pages(manifest, figures=False)  # what is compared is the same without them
        finally:
            os.chdir(here)
        for f in made:
            if f.suffix not in COMPARED:
                continue
            new, old = Path(scratch) / f, root / f
            if not old.exists():
                problems.append(f"{f} is made from the archive but not committed")
            elif new.read_bytes() != old.read_bytes():
                problems.append(f"{f} differs from what the archive gives")
    return problems


def run(cfg: DictConfig) -> StageResult:
    """Makes (or with check=true, checks) every page of the manifest; returns the files made."""
    c: PagesConfig = to_object(cfg, PagesConfig)
    console = stderr_console()
    manifest_path = Path(c.manifest)
    manifest = read_manifest(manifest_path)
    root = manifest_path.resolve().parent.parent  # results/pages.yaml: the repository is results/'s parent
    if c.check:
        problems = check_pages(manifest, root)
        if problems:
            raise ArtefactError(f"{len(problems)} results page files do not match the archive: {'; '.join(problems)}"
                                "; run `make results` and commit what it makes")
        console.print(f"every results page matches the archive ({len(manifest['pages'])} made from results/, "
                      f"{len(manifest['lost'])} marked lost)")
        return StageResult("pages")
    here = Path.cwd()
    os.chdir(root)
    try:
        made = make_pages(manifest)
        problems = _lost_problems(root, manifest["lost"])
    finally:
        os.chdir(here)
    if problems:
        raise ArtefactError("; ".join(problems))
    console.print(f"made {len(manifest['pages'])} results pages from the archive ({len(made)} files)")
    return StageResult("pages", files=tuple(made))
