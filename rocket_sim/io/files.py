"""Output files written under a temporary name and renamed when complete, so that an interrupted run
never leaves a truncated file that looks finished."""
from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TextIO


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
