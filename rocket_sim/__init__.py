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
def _version() -> str:
    """package.xml's version, as the installed distribution records it (setup.py reads it there)."""
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version("rocket_sim")
    except PackageNotFoundError:  # a source tree on PYTHONPATH, not installed
        return "unknown (not installed)"


__version__ = _version()


_NAMES = {"Columns": "rocket_sim.api", "columns": "rocket_sim.api", "fly": "rocket_sim.api",
          "montecarlo": "rocket_sim.api", "rocket": "rocket_sim.api", "SCENARIOS": "rocket_sim.flight.scenarios",
          "default_rocket_path": "rocket_sim.io.config", "load_rocket": "rocket_sim.io.config",
          "load_ork": "rocket_sim.io.openrocket"}
"""The convenience names, imported when first used (PEP 562): ``import rocket_sim`` loads no kernel, so
that a caller (the CLI, the nodes, the tests) can choose numba's cache first (rocket_sim.kernel_cache)."""


def __getattr__(name: str) -> object:
    if name not in _NAMES:
        raise AttributeError(f"module 'rocket_sim' has no attribute {name!r}")
    import importlib
    return getattr(importlib.import_module(_NAMES[name]), name)


__all__ = ["__version__", *_NAMES]
