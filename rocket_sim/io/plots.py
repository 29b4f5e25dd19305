"""PNG plots of a flight: the 3-D path and altitude, speed and acceleration against time."""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rocket_sim.flight.result import OUTPUT_COLUMNS  # noqa: E402

_C = OUTPUT_COLUMNS.index
_MARKED = ("tower_clear", "burnout", "apogee", "separation", "drogue", "main", "parachute_failure", "landed")


def plot_path(result, path):
    fig = plt.figure(figsize=(7, 7))
    ax = fig.add_subplot(projection="3d")
    for name, body in result.bodies.items():
        h, _ = body.history()
        ax.plot(h[:, _C("x")], h[:, _C("y")], h[:, _C("z")], label=name)
        for ev in body.events:
            if ev.name in _MARKED:
                ax.scatter(*ev.position, s=12)
                ax.text(*ev.position, f" {ev.name}", fontsize=7)
    ax.scatter([0], [0], [0], marker="x", color="k", label="launch pad")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_zlabel("altitude (m)")
    ax.set_title(f"{result.config.rocket.name if result.config else ''}: {result.scenario} flight path")
    ax.legend(loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def plot_histories(result, path):
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    for name, body in result.bodies.items():
        h, _ = body.history()
        t = h[:, 0]
        axes[0].plot(t, h[:, _C("z")], label=name)
        axes[1].plot(t, np.linalg.norm(h[:, _C("vx"):_C("vz") + 1], axis=1), label=name)
        axes[2].plot(t, h[:, _C("accel_z")], label=f"{name} accelerometer, roll axis")
        axes[2].plot(t, np.linalg.norm(h[:, _C("accel_x"):_C("accel_y") + 1], axis=1), lw=0.8,
                     label=f"{name} accelerometer, lateral")
        for ev in body.events:
            if ev.name in _MARKED:
                axes[0].axvline(ev.t, color="0.8", lw=0.6)
                axes[0].text(ev.t, axes[0].get_ylim()[1] * 0.02, ev.name, rotation=90, fontsize=7, va="bottom")
    axes[0].set_ylabel("altitude (m)")
    axes[1].set_ylabel("speed (m/s)")
    axes[2].set_ylabel("specific force (m/s²)")
    axes[2].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def plot_flight(result, directory):
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    return [plot_path(result, directory / "flight_path.png"), plot_histories(result, directory / "histories.png")]
