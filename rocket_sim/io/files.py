"""Output files written under a temporary name and renamed when complete, so that an interrupted run
never leaves a truncated file that looks finished."""
from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TextIO

from rocket_sim.io.errors import InputError


@contextmanager
def atomic_open(path: str | Path, newline: str = "") -> Iterator[TextIO]:
    """A text file handle that becomes ``path`` when the block ends without an error; on an error the
    partial file is removed and ``path`` is left as it was."""
    path = Path(path)
    tmp = path.with_name(path.name + ".part")
    try:
        with open(tmp, "w", newline=newline) as fh:
            yield fh
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    tmp.replace(path)


def write_text(path: str | Path, text: str) -> Path:
    """``text`` to ``path``, atomically; returns the path."""
    with atomic_open(path) as fh:
        fh.write(text)
    return Path(path)


def sha256(path: str | Path) -> str:
    """Hex SHA-256 of a file's bytes: what a run records to say which input it read."""
    import hashlib
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def output_directory(path: str | Path) -> Path:
    """``path`` made (with its parents) if missing, for outputs to go in; InputError naming the reason if
    it cannot be (a file or a symlink loop in the way, no permission)."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        try:
            os.stat(path)
            reason = "a file that is not a directory is in the way"
        except OSError as exc:
            reason = exc.strerror
        raise InputError(path, "", f"cannot make the output directory ({reason})") from None
    except OSError as exc:
        raise InputError(path, "", f"cannot make the output directory ({exc.strerror})") from None
    return path


@contextmanager
def run_directory(path: str | Path) -> Iterator[Path]:
    """Hold ``path`` (made if missing) for one run: an exclusive lock on the directory itself, so a
    second run into the same directory is refused instead of mixing its files with the first's. A
    directory this made (or its parents) left empty is removed at the end."""
    import fcntl
    path = Path(path)
    made = [p for p in (path, *path.parents) if not p.exists()]
    output_directory(path)
    fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise InputError(path, "", "in use by another run (choose another --out, or wait for it)") from None
        yield path
    finally:
        os.close(fd)
        for directory in made:  # innermost first: each that this made and that stayed empty
            if directory.exists() and not any(directory.iterdir()):
                directory.rmdir()
