"""PNG plots of a flight: the 3-D path and altitude, speed and acceleration against time."""
from __future__ import annotations

from pathlib import Path

import matplotlib.patches
import numpy as np
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from rocket_sim.core.rocket import RocketConfiguration
from rocket_sim.flight.result import OUTPUT_COLUMNS, FlightResult
from rocket_sim.io.files import output_directory
from rocket_sim.io.logs.flight_log import FlightLog
from rocket_sim.stochastic.wind_model import WindModel

_C = OUTPUT_COLUMNS.index


def _subplots(nrows: int = 1, ncols: int = 1, figsize: tuple = (8, 6), **kwargs):
    """A figure and its axes without pyplot: no backend chosen, no global figure state (the library
    draws files; a user's interactive matplotlib is left as it was)."""
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, **kwargs)


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return Path(path)


def _enu_axes_3d(ax, vertical="altitude (m)"):
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_zlabel(vertical)
    ax.legend(fontsize=8)


_MARKED = ("tower_clear", "burnout", "apogee", "separation", "drogue", "main", "parachute_failure", "landed")


def plot_path(result: FlightResult, path: Path) -> Path:
    fig = Figure(figsize=(7, 7))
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
    return _save(fig, path)


def plot_histories(result: FlightResult, path: Path) -> Path:
    fig, axes = _subplots(3, 1, figsize=(8, 9), sharex=True)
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
    return _save(fig, path)


def plot_flight(result: FlightResult, directory: Path) -> list[Path]:
    directory = Path(directory)
    output_directory(directory)
    return [plot_path(result, directory / "flight_path.png"), plot_histories(result, directory / "histories.png")]


def plot_profile(rocket: RocketConfiguration, path: Path) -> Path:
    """Side view of the rocket with its centres of pressure (Mach 0.3) and of mass (loaded, burnt out),
    like OpenRocket's design view."""
    fig, ax = _subplots(figsize=(10, 3))
    frame = rocket.airframe
    if frame is not None:
        for body in frame.bodies:
            x, r = body.stations()
            ax.fill_between(x, -r, r, color="0.85", lw=0)
            ax.plot(x, r, "k", lw=1)
            ax.plot(x, -r, "k", lw=1)
        for fins in frame.fins:
            outline = np.vstack([fins.outline, fins.outline[:1]])
            for sign in (1, -1):
                ax.plot(fins.position + outline[:, 0], sign * (fins.body_radius + outline[:, 1]), "k", lw=1)
    else:
        radius = rocket.geometry.diameter / 2
        ax.add_patch(matplotlib.patches.Rectangle((0, -radius), rocket.geometry.x_rb, 2 * radius, fc="0.85", ec="k"))
    burn = rocket.burnout_time - rocket.ignition_time
    x_cp = rocket.aero.x_cp({"alpha": 0.0, "mach": 0.3})
    size = rocket.geometry.diameter / 2
    for t, style, label in ((0.0, "o", "CM loaded"), (burn, "s", "CM burnt out")):
        x_cm = rocket.mass_properties(t)[0][1]
        ax.plot([x_cm], [0], style, mfc="none", mec="b", ms=10, label=f"{label} {x_cm:.3f} m")
    ax.plot([x_cp], [0], "x", color="r", ms=12, mew=2, label=f"CP {x_cp:.3f} m")
    x_cm0 = rocket.mass_properties(0.0)[0][1]
    ax.set_title(f"{rocket.name}: static margin {(x_cp - x_cm0) / rocket.geometry.diameter:.2f} cal at launch")
    ax.set_xlabel("distance from the nose tip (m)")
    ax.set_ylabel("m")
    ax.set_aspect("equal")
    ax.set_ylim(-4 * size, 4 * size)
    ax.legend(fontsize=8, loc="upper left")
    return _save(fig, path)


def plot_log_overlay(result: FlightResult, log: FlightLog, launch_time: float, path: Path, title: str = "") -> Path:
    """Simulated against measured altitude, and axial specific force during the boost."""
    body = result.bodies[result.main]
    h, _ = body.history()
    liftoff = body.event("liftoff").t
    t_sim = h[:, 0] - liftoff
    fig, (top, bottom) = _subplots(2, 1, figsize=(8, 8))
    top.plot(log.baro_time - launch_time, log.altitude, ".", ms=2, color="k", label="measured (barometric)")
    top.plot(t_sim, h[:, _C("z")], color="C0", label="simulated")
    top.set_xlabel("time since launch (s)")
    top.set_ylabel("altitude above the pad (m)")
    top.set_title(title)
    boost = (log.accel_time - launch_time >= -0.5) & (log.accel_time - launch_time <= 6.0)
    bottom.plot(log.accel_time[boost] - launch_time, log.specific_force[boost, 2], lw=0.6, color="k",
                label="measured")
    shown = t_sim <= 6.0
    bottom.plot(t_sim[shown], h[shown, _C("accel_z")], color="C1", label="simulated")
    bottom.set_xlabel("time since launch (s)")
    bottom.set_ylabel("axial specific force (m/s²)")
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
        ax.legend()
    return _save(fig, path)


def _ground_axes(ax, fontsize=7, pad_label="launch pad"):
    """East/north axes at equal scale with the pad marked."""
    ax.plot([0], [0], "kx", ms=10, label=pad_label)
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=fontsize)


def _ellipses(ax, mean, cov, label="", color="C1"):
    from rocket_sim.stochastic.statistics import ellipse_outline
    for k, style in ((1.0, "-"), (2.0, "--")):
        outline = ellipse_outline(mean, cov, k)
        ax.plot(outline[:, 0], outline[:, 1], style, color=color, label=f"{label}{k:.0f}σ ellipse")


def plot_landing(layers: list[dict], path: Path, title: str = "", max_points: int = 5000,
                 pooled: tuple[np.ndarray, np.ndarray] | None = None) -> Path:
    """Landing scatter with the Gaussian 1σ and 2σ ellipses (the paper's Figures 11 and 16), one colour
    per layer (an outcome, a body): dicts with name, points (n, 2), and mean and cov (None: points
    only). ``pooled`` = (mean, cov) of all the main body's landings, drawn in grey, when it has more
    than one outcome."""
    fig, ax = _subplots(figsize=(7, 7))
    total = sum(len(layer["points"]) for layer in layers)
    step = max(1, total // max_points)
    for k, layer in enumerate(layers):
        colour = f"C{k}"
        shown = np.asarray(layer["points"])[::step]
        ax.scatter(shown[:, 0], shown[:, 1], s=4, alpha=0.5, color=colour,
                   label=f"{layer['name']} ({len(layer['points'])} landings)")
        if layer.get("cov") is not None:
            _ellipses(ax, layer["mean"], layer["cov"], label=f"{layer['name']}: ", color=colour)
            ax.plot([layer["mean"][0]], [layer["mean"][1]], "+", color=colour, ms=12)
    if pooled is not None:
        _ellipses(ax, pooled[0], pooled[1], label="all landings: ", color="0.5")
    _ground_axes(ax)
    ax.set_title(title)
    return _save(fig, path)


def plot_mean_path(result: FlightResult, mean: ArrayLike, cov: np.ndarray, path: Path) -> Path:
    """The nominal flight path in 3-D with the landing ellipses on the ground (Figure 11, right)."""
    from rocket_sim.stochastic.statistics import ellipse_outline
    fig = Figure(figsize=(7, 7))
    ax = fig.add_subplot(projection="3d")
    h, _ = result.bodies[result.main].history()
    ax.plot(h[:, _C("x")], h[:, _C("y")], h[:, _C("z")], label="nominal flight path")
    for k, style in ((1.0, "-"), (2.0, "--")):
        outline = ellipse_outline(mean, cov, k)
        ax.plot(outline[:, 0], outline[:, 1], np.zeros(len(outline)), style, color="C1", label=f"{k:.0f}σ landing ellipse")
    ax.scatter([0], [0], [0], marker="x", color="k", label="launch pad")
    _enu_axes_3d(ax)
    return _save(fig, path)


def plot_apogees(runs: list[tuple[str, np.ndarray]], path: Path, max_points: int = 100) -> Path:
    """Apogee scatter, one colour per run (Figures 20 and 22); runs: [(label, (k, 3) east/north/altitude)]."""
    fig = Figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    for label, pts in runs:
        pts = pts[:max_points]
        ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=8, label=label)
    _enu_axes_3d(ax, "apogee (m)")
    return _save(fig, path)


def plot_sweep(runs: list[tuple[float, np.ndarray, np.ndarray]], path: Path, parameter: str) -> Path:
    """2σ landing ellipses for each value of a swept sigma (Figures 19, 21 and 23); runs: [(value, mean, cov)]."""
    from rocket_sim.stochastic.statistics import ellipse_outline
    fig, ax = _subplots(figsize=(7, 7))
    for k, (value, mean, cov) in enumerate(runs):
        outline = ellipse_outline(mean, cov, 2.0)
        ax.plot(outline[:, 0], outline[:, 1], color=f"C{k}", label=f"σ({parameter}) = {value:g}")
        ax.plot([mean[0]], [mean[1]], "+", color=f"C{k}")
    ax.plot([0], [0], "kx", ms=10, label="launch pad")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title(f"2σ landing ellipses against σ of {parameter}")
    ax.legend(fontsize=8)
    return _save(fig, path)


def plot_wind_samples(model: WindModel, samples: dict[str, np.ndarray], path: Path) -> Path:
    """Sampled wind difference profiles against height (the paper's Figure 13)."""
    fig, axes = _subplots(1, len(samples), figsize=(4 * len(samples), 6), sharey=True)
    axes = np.atleast_1d(axes)
    for ax, (name, d) in zip(axes, samples.items()):
        for row in d:
            ax.plot(row, model.heights, lw=0.8)
        ax.set_xlabel(f"{name} difference (m/s)")
        ax.grid(alpha=0.3)
        ax.set_title(f"{len(d)} samples, lead time {model.lead_time_h:g} h")
    axes[0].set_ylabel("height above the site (m)")
    return _save(fig, path)


def plot_leave_one_out(rows: list[dict], path: Path) -> Path:
    """Leave-one-out (rocket_sim.analysis.loo): each flight's logged apogee over its simulated [p5, p95]
    (as a ratio to the median), and each GNSS landing (or last fix) over its 1σ and 2σ ellipses."""
    landings = [r for r in rows if "points" in r]
    fig, axes = _subplots(1, 1 + len(landings), figsize=(4.2 * (1 + len(landings)), 4.4), squeeze=False)
    ax = axes[0, 0]
    for k, row in enumerate(rows):
        mid = 0.5 * (row["apogee_p5_m"] + row["apogee_p95_m"])
        ax.plot([k, k], [row["apogee_p5_m"] / mid, row["apogee_p95_m"] / mid], "-", color="C0", lw=6, alpha=0.5)
        ax.plot([k], [row["apogee_logged_m"] / mid], "o", color="C3" if not row["apogee_inside_90"] else "k")
    ax.set_xticks(range(len(rows)), [r["flight"] for r in rows], rotation=45, ha="right", fontsize=8)
    ax.set_ylabel("apogee / mid-interval")
    ax.set_title("apogee: [p5, p95] and the log", fontsize=9)
    ax.grid(alpha=0.3)
    for ax, row in zip(axes[0, 1:], landings):
        points = np.asarray(row["points"])
        ax.scatter(points[:, 0], points[:, 1], s=3, alpha=0.4, color="C0", label=f"{len(points)} simulated")
        _ellipses(ax, row["mean"], row["cov"])
        where = "landing" if row["fix_on_ground"] else f"last fix ({row['fix_height_m']:.0f} m up)"
        ax.plot([row["fix_east_m"]], [row["fix_north_m"]], "*", color="C3", ms=14, label=f"GNSS {where}")
        _ground_axes(ax, 6, "pad")
        ax.set_title(f"{row['flight']}: d² {row['landing_d2']:.2f}, miss {row['miss_nominal_m']:.0f} m", fontsize=9)
    return _save(fig, path)


def plot_ground_tracks(measured: FlightLog, simulated: FlightLog, figures: dict, path: Path) -> Path:
    """The measured (GNSS) and simulated ground tracks, and the miss at the last fix (rocket-sim compare)."""
    fig, ax = _subplots(figsize=(7, 7))
    for label, log, style in (("measured (GNSS)", measured, "k."), ("simulated", simulated, "C0-")):
        _, east, north = log.ground_track
        ax.plot(east, north, style, ms=2, label=label)
    if "fix_miss_m" in figures:
        (fe, fn), (se, sn) = figures["fix_east_north_m"], figures["simulated_at_fix_m"]
        ax.plot([fe, se], [fn, sn], "r--", label=f"miss {figures['fix_miss_m']:.0f} m at the last fix")
    _ground_axes(ax, 8, "pad")
    return _save(fig, path)


def plot_comparison(measured: FlightLog, simulated: FlightLog, figures: dict, out: Path) -> list[Path]:
    """The overlays of rocket-sim compare in ``out``: altitude and axial specific force (the panels both
    sides allow), the ground tracks, and the lateral acceleration in the weathercocking window."""
    shift, launch = figures["time_shift_s"], figures["launch_s"]
    paths = []
    panels = [name for name, shown in (("altitude", measured.has_altitude and simulated.has_altitude),
                                       ("axial", measured.has_axial and simulated.has_axial)) if shown]
    fig, axes = _subplots(len(panels), 1, figsize=(8, 4 * len(panels)), squeeze=False)
    for ax, panel in zip(axes[:, 0], panels):
        if panel == "altitude":
            ax.plot(measured.baro_time - launch, measured.altitude, ".", ms=2, color="k", label="measured")
            ax.plot(simulated.baro_time + shift - launch, simulated.altitude, label="simulated")
            ax.set_ylabel("altitude above the pad (m)")
        else:
            for label, log, offset, style in (("measured", measured, 0.0, {"lw": 0.6, "color": "k"}),
                                              ("simulated", simulated, shift, {})):
                boost = (log.accel_time + offset - launch > -0.5) & (log.accel_time + offset - launch < 8)
                ax.plot(log.accel_time[boost] + offset - launch, log.specific_force[boost, 2], label=label, **style)
            ax.set_ylabel("axial specific force (m/s²)")
        ax.set_xlabel("time since launch (s)")
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    paths.append(out / "altitude_and_axial.png")  # one name whichever panels a log allows
    fig.savefig(paths[-1], dpi=110)
    if measured.ground_track is not None and simulated.ground_track is not None:
        paths.append(plot_ground_tracks(measured, simulated, figures, out / "ground_tracks.png"))
    if "weathercock_window_s" not in figures:
        return paths
    start, length = figures["weathercock_window_s"]
    fig, ax = _subplots(figsize=(8, 4))
    for label, log, offset in (("measured", measured, 0.0), ("simulated", simulated, shift)):
        sel = (log.accel_time + offset - launch >= start - 0.5) & (log.accel_time + offset - launch <= start + length + 0.5)
        for k, axis in enumerate("xy"):
            if np.all(np.isnan(log.specific_force[sel, k])):
                continue
            ax.plot(log.accel_time[sel] + offset - launch, log.specific_force[sel, k], lw=0.8,
                    label=f"{label}, lateral {axis}")
    ax.axvspan(start, start + length, color="0.9", label="weathercocking window")
    ax.set_xlabel("time since launch (s)")
    ax.set_ylabel("lateral specific force (m/s²)")
    ax.set_title("Lateral acceleration during weathercocking (the paper's Figure 17)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    paths.append(out / "lateral_weathercocking.png")
    fig.savefig(paths[-1], dpi=110)
    return paths


def plot_live(rows: list[dict], truth: dict, path: Path, title: str = "") -> Path:
    """A replay through the live prediction (rocket_sim.analysis.live_replay): the predicted landing's miss
    and its 2σ ellipse's semi-axes against the time left to landing, with the ballistic impact point's
    miss; and the predicted means on the ground, coloured by time, about the truth."""
    fig, (ax, ground) = _subplots(1, 2, figsize=(12, 4.8))
    live = [r for r in rows if r["phase"] != "preflight"]
    left = np.array([r["time_to_landing_s"] for r in live])
    for key, label, style in (("miss_m", "miss", "o-"), ("semi_major_2sigma_m", "2σ semi-major", "--"),
                              ("semi_minor_2sigma_m", "2σ semi-minor", ":"),
                              ("impact_point_miss_m", "vacuum impact point's miss", "-")):
        ax.plot(left, [max(r[key], 0.1) for r in live], style, ms=3, label=label, alpha=0.8 if key != "miss_m" else 1)
    outside = [r for r in live if not r["inside_2sigma"]]
    ax.plot([r["time_to_landing_s"] for r in outside], [max(r["miss_m"], 0.1) for r in outside], "x", color="C3",
            ms=8, label="outside 2σ")
    ax.axhline(rows[0]["miss_m"], color="k", lw=0.8, label=f"preflight miss ({rows[0]['miss_m']:.0f} m)")
    ax.set_xlabel("time to landing (s)")
    ax.set_ylabel("m")
    ax.set_yscale("log")
    ax.invert_xaxis()
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    ax.set_title(title, fontsize=9)
    times = np.array([r["time_s"] for r in live])
    scatter = ground.scatter([r["mean_east_m"] for r in live], [r["mean_north_m"] for r in live], c=times, s=10,
                             cmap="viridis", label="predicted (mean)")
    fig.colorbar(scatter, ax=ground, label="s after launch")
    where = "landing" if truth["height_m"] == 0 else f"last fix ({truth['height_m']:.0f} m up)"
    ground.plot([truth["east_m"]], [truth["north_m"]], "*", color="C3", ms=14, label=where)
    ground.plot([rows[0]["mean_east_m"]], [rows[0]["mean_north_m"]], "s", color="k", label="preflight")
    _ground_axes(ground, 7, "pad")
    return _save(fig, path)
