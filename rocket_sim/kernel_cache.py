"""Where numba keeps the compiled kernels: chosen by the program (the CLI, the nodes, the test harness),
never by importing the library, and before the first kernel module is imported (numba fixes a
function's cache location when it is decorated).

A directory named after a hash of the compiled modules' sources: numba invalidates a cached function
when its own file changes, not when a function it calls does, so after an upgrade or an edit a kernel
could load stale code; here any change compiles afresh.
"""
from __future__ import annotations


def configure() -> str:
    """Point numba's cache at this version's kernel directory (made if absent) and return it: under
    NUMBA_CACHE_DIR if set, else the user's cache directory, else (a read-only home) the temporary one."""
    import hashlib
    import os
    from pathlib import Path

    import numba
    here = Path(__file__).resolve().parent
    digest = hashlib.sha256(numba.__version__.encode())
    for part in ("core", "flight", "stochastic"):
        for path in sorted((here / part).glob("*.py")):
            source = path.read_bytes()
            if b"numba" in source:
                digest.update(source)
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "rocket_sim")
    path = os.path.join(base, f"kernels-{digest.hexdigest()[:16]}")
    try:
        os.makedirs(path, exist_ok=True)
    except OSError:
        import tempfile
        path = os.path.join(tempfile.gettempdir(), f"rocket_sim-{os.getuid()}", os.path.basename(path))
        os.makedirs(path, exist_ok=True)
    numba.config.CACHE_DIR = path
    return path
