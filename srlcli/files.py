"""Writing files safely: atomic replacement, a folder proven writable, a lock per artefact, a checksum. Below every
stage and library that writes (runs, datasets, checkpoints): it needs nothing of the project but its errors."""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO

from srlcli.errors import ArtefactError


def ensure_writable_dir(folder: Path) -> None:
    """Creates ``folder`` if needed and proves a file can be written there; raises ArtefactError if not."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".write-test-"):
            pass
    except OSError as exc:
        raise ArtefactError(
            f"cannot write to output folder {folder}: {exc.strerror or exc}; set out_root=<a writable folder>"
        ) from None


@contextmanager
def atomic_write(path: Path) -> Iterator[Path]:
    """Yields a temporary path beside ``path``; renames it onto ``path`` only if the block succeeds."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def file_sha256(path: Path) -> str:
    """Returns the SHA-256 of a file's bytes, read in blocks."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


_HELD: set[Path] = set()  # the artefact locks this process holds: a stage inside a sweep job takes its own again


@contextmanager
def file_lock(artefact: Path, wait: bool = True) -> Iterator[None]:
    """Holds an exclusive lock on ``.<name>.lock`` beside ``artefact`` for the block, so that no two processes
    make the same artefact at once. ``wait``: parallel sweep jobs that would make the same artefact (a shared
    dataset, say) run one after another: the first makes it, the others then find it and skip. Without
    ``wait`` (a stage's own command), an artefact another process is making is refused at once with
    ArtefactError, since its config may differ. Taking a lock this process already holds is a no-op. A POSIX
    advisory lock: released when the holder exits, even if killed. The lock file is removed when the block
    ends (a killed holder leaves it, and the next one takes it over); see ``open_locked`` for why that is safe."""
    created, lock, handle = _locked_file(artefact, wait)
    if handle is None:  # this process holds it already
        yield
        return
    _HELD.add(lock)
    new = not artefact.exists()
    try:
        yield
    except BaseException:
        if new:  # a run folder the block made and left empty (its stage removed what it had begun) goes too
            try:
                artefact.rmdir()
            except OSError:  # not there, not a folder, or it holds what the stage keeps (a checkpoint)
                pass
        if created:  # refused or failed in folders this call made: leave nothing behind
            lock.unlink(missing_ok=True)
            for folder in created:  # innermost first
                try:
                    folder.rmdir()
                except OSError:  # something else was written there meanwhile
                    break
        raise
    finally:
        _HELD.discard(lock)
        release_lock(handle, lock)


def _locked_file(artefact: Path, wait: bool):
    """Returns (the folders made for it, innermost first; the lock file's path; its open handle, locked), the
    handle None when this process holds the lock already. Raises ArtefactError when the folder cannot be made,
    or, without ``wait``, when another process holds the lock."""
    lock = (artefact.parent / f".{artefact.name}.lock").resolve()
    if lock in _HELD:
        return [], lock, None
    handle, created = take_lock(lock, wait, f"another srl process is making {artefact} right now; wait for it "
                                "to finish, or give this run another name (name=... for collect, run=... otherwise)",
                                f"output folder {artefact.parent}", "set out_root=<a writable folder>")
    return created, lock, handle


def take_lock(lock: Path, wait: bool, busy: str, folder: str, fix: str) -> tuple[IO, list[Path]]:
    """``open_locked``, its failures as ArtefactError: ``busy`` where another process holds the lock (without
    ``wait``), "cannot write to ``folder``: <why>; ``fix``" where its folder cannot be made or written."""
    try:
        return open_locked(lock, wait)
    except BlockingIOError:
        raise ArtefactError(busy) from None
    except OSError as exc:
        raise ArtefactError(f"cannot write to {folder}: {exc.strerror or exc}; {fix}") from None


def open_locked(lock: Path, wait: bool) -> tuple[IO, list[Path]]:
    """Opens the lock file ``lock`` (making its folders) and takes an exclusive POSIX lock on it: (its handle,
    the folders made for it, innermost first). Without ``wait`` a lock another process holds raises
    BlockingIOError; a folder that cannot be made or written raises OSError. Let go with ``release_lock``.

    A holder removes the lock file before it lets go, so a process that opened the file and waited on it may
    then hold a lock on a file no longer at its path, while a newcomer locks a new file there: two holders.
    Hence the re-check, as every lock that unlinks its file must do: locked, the file must still be the one at
    the path (same device and inode), else it is closed and the path opened and locked again."""
    import fcntl

    created: list[Path] = []
    while True:
        created += [d for d in (lock.parent, *lock.parent.parents) if not d.exists()]
        lock.parent.mkdir(parents=True, exist_ok=True)
        handle = open(lock, "a")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX if wait else fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BaseException:
            handle.close()
            raise
        held = os.fstat(handle.fileno())
        try:
            now = os.stat(lock)
        except FileNotFoundError:  # its holder removed it while this process waited
            now = None
        if now is not None and (now.st_dev, now.st_ino) == (held.st_dev, held.st_ino):
            return handle, created
        handle.close()  # closing lets go of the lock on the removed file


def release_lock(handle: IO, lock: Path) -> None:
    """Lets go of a lock ``open_locked`` took, removing its file first: while it is still held, so a waiter
    that opened it finds it gone and takes a new one."""
    import fcntl

    lock.unlink(missing_ok=True)
    fcntl.flock(handle, fcntl.LOCK_UN)
    handle.close()
