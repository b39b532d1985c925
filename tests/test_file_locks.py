"""An artefact's lock (srlcli/files.py ``file_lock``): processes that make the same artefact exclude each
other, and no lock file is left beside the artefact once its maker is done."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from srlcli.errors import ArtefactError
from srlcli.runs import file_lock

# Each contender takes the lock ``rounds`` times; inside it, a marker file made with O_EXCL proves that no other
# holder is inside too (a second holder's O_EXCL fails), and a counter read and written back non-atomically
# loses counts if two are inside at once.
CONTENDER = textwrap.dedent("""
    import os, sys, time
    from pathlib import Path
    from srlcli.runs import file_lock

    artefact, rounds = Path(sys.argv[1]), int(sys.argv[2])
    marker, counter = artefact.parent / "inside", artefact.parent / "counter"
    overlaps = 0
    for _ in range(rounds):
        with file_lock(artefact, wait=True):
            try:
                os.close(os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
            except FileExistsError:
                overlaps += 1
            n = int(counter.read_text() or 0) if counter.exists() else 0
            time.sleep(0.001)
            counter.write_text(str(n + 1))
            marker.unlink(missing_ok=True)
    print(overlaps)
""")


def test_processes_contending_for_one_artefact_exclude_each_other(tmp_path: Path):
    artefact, contenders, rounds = tmp_path / "data" / "train.npz", 4, 60
    artefact.parent.mkdir()
    procs = [subprocess.Popen([sys.executable, "-c", CONTENDER, str(artefact), str(rounds)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(contenders)]
    results = [p.communicate(timeout=120) for p in procs]
    assert all(p.returncode == 0 for p in procs), [err for _, err in results]
    assert [int(out) for out, _ in results] == [0] * contenders  # never two holders at once
    assert int((artefact.parent / "counter").read_text()) == contenders * rounds  # no count lost
    assert not list(artefact.parent.glob(".*.lock"))


def test_a_lock_held_by_another_process_refuses_without_wait_and_is_kept_until_released(tmp_path: Path):
    artefact = tmp_path / "data" / "train.npz"
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys; from pathlib import Path; from srlcli.runs import file_lock\n"
         "with file_lock(Path(sys.argv[1])):\n    print('held', flush=True); sys.stdin.readline()", str(artefact)],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        lock = artefact.parent / ".train.npz.lock"
        assert lock.exists()  # while held, its file is there
        with pytest.raises(ArtefactError, match="another srl process is making"):
            with file_lock(artefact, wait=False):
                pass
        assert lock.exists()  # the refused one leaves the holder's lock as it was
    finally:
        holder.communicate("\n", timeout=30)
    assert holder.returncode == 0
    assert not lock.exists()  # released: removed
    with file_lock(artefact, wait=False):  # and free again
        assert lock.exists()
    assert not lock.exists()


def test_a_lock_file_a_killed_holder_left_is_taken_over_and_removed(tmp_path: Path):
    artefact = tmp_path / "train.npz"
    stale = tmp_path / ".train.npz.lock"
    stale.touch()  # what a holder killed inside its block leaves: the file, no lock on it
    with file_lock(artefact, wait=False):
        pass
    assert not stale.exists()


def test_a_failed_block_in_folders_it_made_leaves_no_folder_and_no_lock(tmp_path: Path):
    artefact = tmp_path / "outputs" / "small_square" / "data" / "train.npz"
    with pytest.raises(RuntimeError):
        with file_lock(artefact, wait=False):
            raise RuntimeError("the stage failed")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_a_collect_leaves_no_lock_file(srl, tmp_path: Path):
    proc = srl("collect", "samples=200", "preview_frames=2", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    made = sorted(p.relative_to(tmp_path).as_posix() for p in (tmp_path / "outputs").rglob("*"))
    assert "outputs/small_square/data/train.npz" in made
    assert not [p for p in made if p.endswith(".lock")], made
    again = srl("collect", "samples=300", "preview_frames=2", cwd=tmp_path)  # refused: its config changed
    assert again.returncode == 2 and "overwrite=true" in again.stderr, again.stderr
    assert sorted(p.relative_to(tmp_path).as_posix() for p in (tmp_path / "outputs").rglob("*")) == made
