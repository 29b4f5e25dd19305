"""``rocket-sim montecarlo`` and ``rocket-sim wind``: the stochastic layer from the command line."""
from __future__ import annotations

import argparse
import json
import math
import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

import numpy as np

from rocket_sim import __version__
from rocket_sim.cli.common import bounded, progress_bar
from rocket_sim.flight.scenarios import fly
from rocket_sim.io.config import default_rocket_path, load_rocket
from rocket_sim.io.errors import InputError, read_input
from rocket_sim.io.files import run_directory, sha256, write_text
from rocket_sim.io.flights import CsvSink, iter_landings
from rocket_sim.io.profile import load_forecast
from rocket_sim.io.uncertainty import resolve_uncertainty
from rocket_sim.io.wind_pairs import (
    default_wind_model_path,
    load_wind_model,
    no_forecast_model_path,
)
from rocket_sim.stochastic import montecarlo as mc
from rocket_sim.stochastic.montecarlo import MAX_FLIGHTS, MonteCarloSpec
from rocket_sim.stochastic.sampling import DRAWS, SigmaError, parse_sigmas
from rocket_sim.stochastic.sinks import Sink


def _points(text, width, what):
    try:
        values = [[float(v) for v in item.split(",")] for item in text.split(";") if item.strip()]
    except ValueError:
        raise SigmaError(f"{what}: expected numbers, got '{text}'") from None
    if not values or any(len(v) != width for v in values):
        raise SigmaError(f"{what}: expected groups of {width} comma-separated numbers, got '{text}'")
    if not all(math.isfinite(x) for v in values for x in v):
        raise SigmaError(f"{what}: every number must be finite, got '{text}'")
    return values


def _crosses(a, b, c, d):
    """True if segments ab and cd cross at a point inside both."""
    def side(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    return side(a, b, c) * side(a, b, d) < 0 and side(c, d, a) * side(c, d, b) < 0


def _polygon(text):
    """--polygon's vertices: at least three, enclosing an area, its edges crossing nowhere (a
    self-intersecting outline has no inside to be in)."""
    points = _points(text, 2, "--polygon")
    n = len(points)
    edges = [(points[k], points[(k + 1) % n]) for k in range(n)]
    for i in range(n):
        for j in range(i + 2, n - (i == 0)):
            if _crosses(*edges[i], *edges[j]):
                raise SigmaError(f"--polygon: edges {i + 1} and {j + 1} cross: the outline must not intersect itself")
    area = 0.5 * sum(points[k][0] * points[(k + 1) % n][1] - points[(k + 1) % n][0] * points[k][1] for k in range(n))
    if n < 3 or area == 0:
        raise SigmaError(f"--polygon: needs at least three vertices around an area, got '{text}'")
    return points


def _keep_out(text):
    values = _points(text, 3, "--keep-out")
    if len(values) != 1 or values[0][2] <= 0:
        raise SigmaError(f"--keep-out: expected one EAST,NORTH,RADIUS with a positive radius, got '{text}'")
    return values[0]


def build_spec(args: argparse.Namespace) -> tuple[MonteCarloSpec, dict]:
    """(MonteCarloSpec, inputs): the run, and what it read (paths, SHA-256 of every file, settings)
    for summary.json, so that a run can be reproduced and --rerun checked against it."""
    config_path = Path(args.config or default_rocket_path())
    config = mc.with_tolerance(load_rocket(config_path), args.rtol)
    forecast_path = args.forecast or config.weather
    forecast = load_forecast(forecast_path, config.site)
    model_path = None if args.no_wind_model else Path(args.wind_model or (default_wind_model_path() if forecast is not None
                                                                           else no_forecast_model_path()))
    wind_model = None if model_path is None else load_wind_model(model_path)
    uncertainty, uncertainty_path = resolve_uncertainty(args.uncertainty)
    spec = mc.MonteCarloSpec(config, args.n, args.seed, parse_sigmas(args.sigma or [], uncertainty.sigmas), forecast,
                             wind_model, args.scenario, args.wind_noise, draws=args.draws, means=uncertainty.means)
    # Said once the inputs are known to be good, on stderr (stdout may be --json).
    if model_path is None:
        print("rocket-sim: note: --no-wind-model: " + ("no forecast either: still air, the standard atmosphere"
              if forecast is None else "every flight flies the forecast as it is"), file=sys.stderr)
    elif wind_model is not None and wind_model.against_forecast != (forecast is not None):
        print(f"rocket-sim: warning: {model_path} models "
              + ("a forecast's error, and there is no forecast: the wind is drawn too narrowly"
                 if wind_model.against_forecast else "the wind itself, for a flight without a forecast, and there is "
                 "one: the wind is drawn twice over"), file=sys.stderr)
    elif forecast is None:
        print("rocket-sim: note: no forecast (--forecast, or the description's launch.weather): the standard "
              "atmosphere, and the wind drawn as the fleet's ERA5 hours show it, in no particular direction",
              file=sys.stderr)
    elif not args.wind_model:
        print("rocket-sim: note: the shipped wind uncertainty model (ERA5 against the wind the fleet's descent tracks "
              "measured it; rocket-sim wind fit makes one from your site's pairs)", file=sys.stderr)
    inputs = {"rocket_sim": __version__, "config": str(config_path.resolve()), "config_sha256": sha256(config_path),
              "forecast": str(Path(forecast_path).resolve()) if forecast_path else None,
              "forecast_sha256": sha256(forecast_path) if forecast_path else None,
              "wind_model": str(model_path.resolve()) if model_path else None,
              "wind_model_sha256": sha256(model_path) if model_path else None,
              "uncertainty": str(uncertainty_path.resolve()) if uncertainty_path else "paper",
              "uncertainty_sha256": sha256(uncertainty_path) if uncertainty_path else None,
              "n": spec.n, "seed": spec.seed, "rtol": args.rtol, "sigmas": dict(spec.sigmas), "means": dict(spec.means),
              "scenario": spec.scenario_name, "wind_noise": bool(args.wind_noise), "draws": spec.draws}
    return spec, inputs


RERUN_KEYS = ("config_sha256", "forecast_sha256", "wind_model_sha256", "seed", "rtol", "sigmas", "means", "scenario",
              "wind_noise", "draws")
"""What must match for flight i of a run to be the same flight (not n: a flight comes from (seed, i))."""


def _check_rerun_inputs(inputs, out):
    path, flights = out / "summary.json", out / "flights.csv"
    if not path.exists():
        if flights.exists():
            raise InputError(flights, "", "has no summary.json beside it: which inputs flew it cannot be checked")
        return
    try:
        summary = json.loads(read_input(path, "run summary"))
        recorded = summary.get("inputs")
    except (ValueError, AttributeError):
        raise InputError(path, "", "not a summary.json of rocket-sim montecarlo") from None
    if not recorded:
        raise InputError(path, "inputs", "the run did not record its inputs (written by an older rocket-sim): "
                                         "run it again to rerun its flights")
    if flights.exists() and summary.get("flights_sha256") != sha256(flights):
        raise InputError(flights, "", "was changed after the run (its SHA-256 is not the one summary.json recorded)")
    differ = [k for k in RERUN_KEYS if recorded.get(k) != inputs[k]]
    if differ:
        names = {"config_sha256": "config", "forecast_sha256": "forecast", "wind_model_sha256": "wind_model"}
        said = "; ".join(f"{names.get(k, k)}: run {recorded.get(names.get(k, k), recorded.get(k))!r}, "
                         f"now {inputs.get(names.get(k, k), inputs.get(k))!r}" for k in differ)
        raise InputError(path, "inputs", f"--rerun with other inputs than the run's ({said}): give the run's "
                                         "options to compare the same flight")


def landing_layers(summary: dict, flights: Sink) -> list[dict]:
    """The landing layers of a run for plots and maps: the main body's landings by outcome (nominal,
    parachute failed) when it has both, else as one; a two-stage run's booster as another layer.
    Dicts of name, points (n, 2), mean and cov (None without statistics). ``flights``: the run's sink."""
    def stats(s):
        if "landing_cov" not in s:
            return None, None
        return np.array([s["landing_mean_east_m"], s["landing_mean_north_m"]]), np.array(s["landing_cov"])

    rows = list(flights.rows(("landing_east_m", "landing_north_m", "failed")))
    landed = np.vstack(rows) if rows else np.zeros((0, 3))
    layers = []
    outcomes = summary.get("by_outcome", {})
    if outcomes:
        for name, chute_failed in (("nominal", False), ("parachute_failed", True)):
            if name in outcomes:
                mean, cov = stats(outcomes[name])
                layers.append({"name": name.replace("_", " "), "points": landed[(landed[:, 2] > 0) == chute_failed, :2],
                               "mean": mean, "cov": cov})
    else:
        mean, cov = stats(summary)
        layers.append({"name": "upper stage" if "booster" in summary else "landings", "points": landed[:, :2],
                       "mean": mean, "cov": cov})
    if "booster" in summary:
        rows = list(flights.rows(("booster_landing_east_m", "booster_landing_north_m"), status="booster_status"))
        mean, cov = stats(summary["booster"])
        layers.append({"name": "booster", "points": np.vstack(rows) if rows else np.zeros((0, 2)), "mean": mean,
                       "cov": cov})
    return layers


def _outputs(spec, result, out):
    """Plots, GeoJSON and KML of a run: (paths written, (k, 3) apogee points of the landed flights)."""
    from rocket_sim.io.geo import write_geojson, write_kml
    from rocket_sim.io.plots import plot_apogees, plot_landing, plot_mean_path
    summary = result.summary
    paths = []
    if "landing_cov" not in summary:
        return paths, None
    mean = np.array([summary["landing_mean_east_m"], summary["landing_mean_north_m"]])
    cov = np.array(summary["landing_cov"])
    apogees = np.vstack(list(result.sink.rows(("apogee_east_m", "apogee_north_m", "apogee_m"))))
    layers = landing_layers(summary, result.sink)
    title = f"{spec.config.rocket.name}: {summary['n_landed']} flights, seed {spec.seed}"
    paths.append(plot_landing(layers, out / "landing.png", title,
                              pooled=(mean, cov) if summary.get("by_outcome") else None))
    paths.append(plot_apogees([(title, apogees)], out / "apogee.png", max_points=1000))
    try:
        nominal = fly(spec.config, spec.forecast_atmosphere(), scenario=spec.scenario)
        paths.append(plot_mean_path(nominal, mean, cov, out / "mean_path.png"))
    except Exception as exc:  # a nominal flight that fails must not lose the run's outputs
        print(f"rocket-sim: warning: nominal flight for the path plot failed ({exc})", file=sys.stderr)
    paths.append(write_geojson(out / "landing.geojson", layers, spec.config.site))
    paths.append(write_kml(out / "landing.kml", layers, spec.config.site))
    return paths, apogees


def montecarlo(args: argparse.Namespace) -> int:
    spec, inputs = build_spec(args)
    polygon = _polygon(args.polygon) if args.polygon is not None else None
    keep_out = _keep_out(args.keep_out) if args.keep_out is not None else None
    out = Path(args.out)
    if args.rerun is not None:
        _check_rerun_inputs(inputs, out)
        return _rerun(spec, args.rerun, out)
    runs, name = _sweep_runs(args, spec)
    with run_directory(out), _interruptible() as stop:
        return _run_all(args, runs, name, inputs, polygon, keep_out, out, stop)


class _Stop(threading.Event):
    """Set by a signal, which it remembers (the exit status is 128 + its number)."""
    signal: int = 0


@contextmanager
def _interruptible() -> Iterator[_Stop]:
    """SIGINT and SIGTERM ask the run to stop (the flights under way finish, the completed ones are
    kept and written as a cancelled run) instead of killing it mid-write."""
    stop = _Stop()

    def handler(signum, frame):
        stop.signal = signum
        stop.set()

    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


def _sweep_runs(args, spec):
    """[(value or None, spec)]: the run, or one per value of --sweep NAME=V1,V2,..., and the name."""
    if not args.sweep:
        return [(None, spec)], None
    name, _, values = args.sweep.partition("=")
    try:
        levels = [float(v) for v in values.split(",") if v.strip()]
    except ValueError:
        levels = []
    if not name or not levels:
        raise SigmaError(f"--sweep: expected name=v1,v2,..., got '{args.sweep}'") from None
    return [(v, replace(spec, sigmas=parse_sigmas({name: v}, spec.sigmas))) for v in levels], name


def _run_all(args, runs, name, inputs, polygon, keep_out, out, stop):
    reports = []
    for value, s in runs:
        if stop.is_set():
            break
        where = out if value is None else out / f"sweep_{name}_{value:g}"
        with progress_bar("Monte Carlo", "flight", enabled=not args.json) as progress:
            result = mc.run(s, CsvSink(where), chunk_size=args.batch_size, workers=args.workers,
                            scheduler=args.scheduler, polygon=polygon, keep_out=keep_out, progress=progress,
                            should_stop=stop.is_set)
        written, apogees = _outputs(s, result, where)
        write_text(where / "summary.json", json.dumps(
            {**result.summary, "inputs": {**inputs, "sigmas": dict(s.sigmas)},
             "flights_sha256": sha256(result.sink.path)}, indent=2))
        reports.append((value, result, written, apogees))
    if args.sweep:
        from rocket_sim.io.plots import plot_apogees, plot_sweep
        done = [(v, r, apogees) for v, r, _, apogees in reports if "landing_cov" in r.summary]
        plot_sweep([(v, [r.summary["landing_mean_east_m"], r.summary["landing_mean_north_m"]],
                     np.array(r.summary["landing_cov"])) for v, r, _ in done], out / f"sweep_{name}.png", name)
        plot_apogees([(f"σ({name}) = {v:g}", apogees) for v, _, apogees in done], out / f"sweep_{name}_apogee.png")
        document = {"sweep": {"parameter": name, "runs": [dict(value=v, **r.summary) for v, r, _, _ in reports]}}
    else:
        document = reports[0][1].summary
    if args.json:
        print(json.dumps(document))
    else:
        for value, result, written, _ in reports:
            print(format_mc_summary(result.summary, value, name if args.sweep else None))
            print(f"wrote {result.sink.path}")
            for path in written:
                print(f"wrote {path}")
    if stop.is_set():
        kept = sum(r.summary["n"] for _, r, _, _ in reports)
        print(f"rocket-sim: interrupted: the {kept} flights completed are kept in {out} (summary.json says "
              "cancelled)", file=sys.stderr)
        return 128 + stop.signal
    return 0


def format_mc_summary(s: dict, value: float | None = None, name: str | None = None, body: str | None = None) -> str:
    head = f"Monte Carlo, {s.get('scenario', '')}, seed {s.get('seed', '')}" + (f", σ({name}) = {value:g}" if name else "")
    if body:
        head = f"  {body}:"
    lines = [head, f"  flights {s['n']}, landed {s['n_landed']}, failed {s['n_failed']}, "
                   f"parachute failures {s['n_parachute_failures']}"]
    if s.get("failure_reasons"):
        lines.append("  failed because: " + ", ".join(f"{reason.replace('_', ' ')} {count}"
                                                      for reason, count in sorted(s["failure_reasons"].items())))
    if "landing_cov" in s:
        e1, e2 = s["ellipse_1sigma"], s["ellipse_2sigma"]
        emp = s.get("ellipse_content_empirical", {})
        lines += [
            f"  mean landing point [E, N]      [{s['landing_mean_east_m']:.1f}, {s['landing_mean_north_m']:.1f}] m",
            f"  1σ ellipse (39.3 % if Gaussian) {e1[0]:.1f} x {e1[1]:.1f} m, major axis {e1[2]:.0f}° from north; "
            f"holds {100 * emp.get('1sigma', math.nan):.1f} %",
            f"  2σ ellipse (86.5 % if Gaussian) {e2[0]:.1f} x {e2[1]:.1f} m; "
            f"holds {100 * emp.get('2sigma', math.nan):.1f} %",
            f"  apogee                          {s['apogee_mean_m']:.1f} ± {s['apogee_std_m']:.1f} m",
        ]
        lines += [f"  note: {note}" for note in s.get("notes", [])]
        for outcome, o in s.get("by_outcome", {}).items():
            if "ellipse_2sigma" in o:
                e = o["ellipse_2sigma"]
                lines.append(f"  {outcome.replace('_', ' '):<31} {o['n']} flights, mean "
                             f"[{o['landing_mean_east_m']:.1f}, {o['landing_mean_north_m']:.1f}] m, 2σ ellipse "
                             f"{e[0]:.1f} x {e[1]:.1f} m")
        for key, label in (("p_inside_polygon", "P(inside polygon)"), ("p_outside_keep_out", "P(outside keep-out)")):
            if key in s:
                p, a = s[key], s[key]["over_all_flights"]
                lines.append(f"  {label:<31} {p['p']:.4f} (95 % CI {p['ci95'][0]:.4f}-{p['ci95'][1]:.4f}) of "
                             f"{s['n_landed']} landed")
                if a["outcome_unknown"]:
                    lines.append(f"  {'':<31} {a['lower']:.4f}-{a['upper']:.4f} of all {a['n']} flights "
                                 f"({a['outcome_unknown']} failed: outcome unknown)")
    if "booster" in s:
        lines.append(format_mc_summary(s["booster"], body="booster"))
    return "\n".join(lines)


def _rerun(spec, index, out):
    if not 0 <= index < spec.n:
        raise SigmaError(f"--rerun: flight {index} is not in a run of {spec.n}")
    s = mc.rerun(spec, index).summary()
    print(f"flight {index} alone: landing [{s['landing_east_m']:.3f}, {s['landing_north_m']:.3f}] m, "
          f"apogee {s['apogee_m']:.2f} m")
    recorded = out / "flights.csv"
    if recorded.exists():
        columns = ("index", "landing_east_m", "landing_north_m")
        for row in iter_landings(recorded, columns=columns, landed_only=False):
            hit = row[row[:, 0] == index]
            if hit.size:
                print(f"flight {index} in {recorded}: landing [{hit[0, 1]:.3f}, {hit[0, 2]:.3f}] m")
    return 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("montecarlo", help="landing dispersion: stochastic parameters and wind, many flights")
    p.add_argument("config", nargs="?", help="rocket description YAML (default: the embedded demo rocket)")
    p.add_argument("-n", type=bounded(int, 1, MAX_FLIGHTS), default=500, help="number of flights (default 500)")
    p.add_argument("--seed", type=bounded(int, 0, 2**32 - 1), default=1,
                   help="random seed: flight i of seed S is the same in any run (default 1)")
    p.add_argument("--forecast", metavar="PROFILE", help="forecast profile (default: the description's weather)")
    p.add_argument("--wind-model", metavar="MODEL", help="wind uncertainty model JSON (default: the placeholder)")
    p.add_argument("--no-wind-model", action="store_true", help="no wind uncertainty: the forecast as it is")
    p.add_argument("--wind-noise", action="store_true", help="add the model's white noise to sampled profiles")
    p.add_argument("--uncertainty", metavar="FILE|fleet|paper",
                   help="parameter means and sigmas: a rocket-sim calibrate file, 'fleet' (the default: learned "
                        "from the shipped fleet) or 'paper' (Table 7)")
    p.add_argument("--sigma", action="append", metavar="NAME=VALUE", help="override a sigma (over --uncertainty's)")
    p.add_argument("--sweep", metavar="NAME=V1,V2,...", help="one run per sigma value (Section 5.4)")
    p.add_argument("--draws", choices=DRAWS, default="truncated",
                   help="scale coefficients: N(1, sigma^2) truncated to positive values (default), or the "
                        "paper's Gaussian as printed")
    p.add_argument("--scenario", help="simple, dual_deploy, parachute_failure or two_stage")
    p.add_argument("--polygon", metavar="E,N;E,N;...", help="area (m from the pad): P(landing inside)")
    p.add_argument("--keep-out", metavar="E,N,R", help="circle (m): P(landing outside)")
    p.add_argument("--rtol", type=bounded(float, 1e-12, 0.1), default=mc.MC_TOLERANCE,
                   help=f"integration tolerance, rtol = atol (default {mc.MC_TOLERANCE:g})")
    p.add_argument("--workers", type=bounded(int, 1, 256), default=2, help="threads flying the flights (default 2)")
    p.add_argument("--batch-size", type=bounded(int, 1, 1_000_000), default=mc.BATCH_SIZE,
                   help=f"flights per chunk written to disk (default {mc.BATCH_SIZE})")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask distributed scheduler to run the batches on")
    p.add_argument("--rerun", type=int, metavar="INDEX", help="fly one flight of the run alone and compare")
    p.add_argument("--out", metavar="DIR", default="out/montecarlo",
                   help="flights.csv, summary.json, plots, KML and GeoJSON (default out/montecarlo)")
    p.add_argument("--json", action="store_true", help="print the statistics as one JSON object")
    p.set_defaults(func=montecarlo)
