"""rocket_sim: stochastic six-degree-of-freedom flight simulator for passively controlled rockets.

After Box, Bishop and Hunt, "A stochastic six-degree-of-freedom flight simulator for passively
controlled high power rockets". Conventions (used throughout, SI units):

- World frame ENU: x east, y north, z up, origin at the launch pad (REP 103).
- Body frame: x yaw axis, y pitch axis, z roll axis, the roll axis pointing from tail to nose.
  The reference orientation (identity quaternion) is the rocket standing vertical.
- Positions along the body (x_cm, x_cp, x_f, accelerometer) are measured from the nose tip, aft positive.
- Wind W is the air's velocity; the rocket's air-relative velocity is V = X_dot - W.

A flight in a few lines (rocket_sim.api)::

    import rocket_sim as rs
    config = rs.load_rocket("launch_configs/rockets/paper_l730.yaml")  # or rs.rocket({...}) from a mapping
    result = rs.fly(config)             # in the description's launch.weather, if it names one
    print(result.summary())
    table = rs.columns(result)          # named columns with units; table.to_pandas()
"""
__version__ = "0.1.0"


def _kernel_cache():
    """Where numba keeps the compiled kernels: a directory named after a hash of the compiled modules'
    sources. numba invalidates a cached function when its own file changes, not when a function it
    calls does, so after an upgrade a kernel could load stale code: here any change compiles afresh.
    Under NUMBA_CACHE_DIR if set, else the user's cache directory (an install may be read-only)."""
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
    except OSError:  # a read-only home: the temporary directory, still keyed by the sources
        import tempfile
        path = os.path.join(tempfile.gettempdir(), f"rocket_sim-{os.getuid()}", os.path.basename(path))
        os.makedirs(path, exist_ok=True)
    numba.config.CACHE_DIR = path


_kernel_cache()

from rocket_sim.api import Columns, columns, fly, montecarlo, rocket  # noqa: E402
from rocket_sim.flight.scenarios import SCENARIOS  # noqa: E402
from rocket_sim.io.config import default_rocket_path, load_rocket  # noqa: E402
from rocket_sim.io.openrocket import load_ork  # noqa: E402

__all__ = ["__version__", "Columns", "SCENARIOS", "columns", "default_rocket_path", "fly", "load_ork", "load_rocket",
           "montecarlo", "rocket"]
