"""``rocket-sim predict``: a recorded flight (a flight computer's log with its GNSS track, or a bag)
replayed through the live landing prediction, as the landing_predictor node makes it; or, with
``--fleet``, each of the fleet's tracked flights, learned from the other flights alone."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from rocket_sim.cli.common import bounded, plain, progress_bar
from rocket_sim.io.errors import InputError
from rocket_sim.io.files import output_directory, write_text


def _recorded(args):
    """(name, FlightLog) of the LOG argument: a bag directory or a log file, with --gnss attached."""
    path = Path(args.log)
    if path.is_dir():
        from rocket_sim.ros.log_bag import bag_to_log
        log = bag_to_log(path)
    else:
        from rocket_sim.io.logs import load_log
        log = load_log(path, args.kind, args.columns)
    if args.gnss:
        from rocket_sim.io.logs.gnss import attach_track, load_gnss
        attach_track(log, load_gnss(args.gnss))
    return path.stem or path.name, log


def _one(args):
    from rocket_sim.analysis.live_replay import goals, replay, telemetry, truth
    from rocket_sim.io.config import load_rocket
    from rocket_sim.io.profile import load_forecast
    from rocket_sim.io.uncertainty import resolve_uncertainty
    from rocket_sim.io.wind_pairs import default_wind_model_path, load_wind_model, no_forecast_model_path
    from rocket_sim.stochastic.live import LivePredictor
    name, log = _recorded(args)
    config = load_rocket(args.sim)
    forecast = load_forecast(args.forecast or config.weather, config.site)
    wind = load_wind_model(args.wind_model or (default_wind_model_path() if forecast is not None
                                               else no_forecast_model_path()))
    uncertainty, _ = resolve_uncertainty(args.uncertainty)
    try:
        point = truth(log)
    except ValueError as exc:
        raise InputError(args.log, "", f"{exc}: give the track with --gnss") from None
    try:
        sizes = {k: v for k, v in (("n_ascent", args.n_ascent), ("n_descent", args.n_descent)) if v is not None}
        predictor = LivePredictor(config, forecast, wind, uncertainty.sigmas, uncertainty.means, seed=args.seed,
                                  floor=point["height_m"], **sizes)
    except ValueError as exc:
        raise InputError(args.sim, "", str(exc)) from None
    warnings: list[str] = []
    with progress_bar("predicting", "s", not args.json) as bar:
        def tick(row: dict) -> None:
            if bar is not None:
                bar(int(max(row["time_s"], 0)), int(point["time_s"]))
        rows = replay(predictor, telemetry(log), point, config.site, args.rate, warnings.append, tick)
        if bar is not None:
            bar(int(point["time_s"]), int(point["time_s"]))
    return [{"flight": name, "truth": point, "rows": rows, "goals": goals(rows), "warnings": warnings}]


def _fleet(args):
    from rocket_sim.analysis.fleet import default_fleet_path, load_fleet
    from rocket_sim.analysis.live_replay import fleet_replay
    fleet = load_fleet(default_fleet_path() if args.fleet is True else args.fleet)
    return fleet_replay(fleet, args.rate, args.flights.split(",") if args.flights else None,
                        lambda text: print(text, file=sys.stderr))


def format_replay(replay: dict) -> str:
    t = replay["truth"]
    where = "the landing" if t["height_m"] == 0 else f"the last fix, {t['height_m']:.0f} m up"
    lines = [f"{replay['flight']}: scored at {where}, {t['time_s']:.1f} s after launch",
             f"{'t s':>6} {'to go s':>7} {'phase':<9} {'open':>4} {'miss m':>7} {'2σ major':>8} {'2σ minor':>8} "
             f"{'d2':>6} {'in 2σ':>5} {'IIP m':>7} {'cost s':>6}"]
    for r in replay["rows"]:
        lines.append(f"{r['time_s']:>6.1f} {r['time_to_landing_s']:>7.1f} {r['phase']:<9} {r['canopies']:>4d} "
                     f"{r['miss_m']:>7.0f} {r['semi_major_2sigma_m']:>8.0f} {r['semi_minor_2sigma_m']:>8.0f} "
                     f"{r['d2']:>6.2f} {'yes' if r['inside_2sigma'] else 'NO':>5} {r['impact_point_miss_m']:>7.0f} "
                     f"{r['cost_s']:>6.2f}")
    g = replay["goals"]
    lines.append(f"from apogee: {g['inside_2sigma_from_apogee']} of {g['descent_updates']} updates inside 2σ; miss at "
                 f"apogee {g['apogee_miss_m']:.0f} m against the preflight {g['preflight_miss_m']:.0f} m; 60 s and 30 s "
                 f"before: {g['miss_60s_before_m']:.0f} m, {g['miss_30s_before_m']:.0f} m; largest under the last "
                 f"canopy {g['max_miss_under_last_canopy_m']:.0f} m; slowest update {g['max_cost_s']:.2f} s")
    if replay["warnings"]:
        lines.append(f"{len(replay['warnings'])} telemetry warnings, the first: {replay['warnings'][0]}")
    return "\n".join(lines)


def predict(args: argparse.Namespace) -> int:
    if args.fleet is None and args.log is None:
        raise InputError("predict", "", "give a log or bag (with --sim ROCKET.yaml), or --fleet")
    if args.fleet is None and args.sim is None:
        raise InputError(args.log, "", "give the rocket description it flew with --sim ROCKET.yaml")
    replays = _fleet(args) if args.fleet is not None else _one(args)
    out = Path(args.out)
    output_directory(out)
    from rocket_sim.io.plots import plot_live
    written = [write_text(out / "live.json", json.dumps(replays, indent=2, default=plain))]
    for r in replays:
        written.append(plot_live(r["rows"], r["truth"], out / f"live_{r['flight']}.png", r["flight"]))
    if args.json:
        print(json.dumps(replays, default=plain))
    else:
        print("\n\n".join(format_replay(r) for r in replays))
    for path in written:
        print(f"wrote {path}", file=sys.stderr if args.json else sys.stdout)
    return 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("predict", help="a recorded flight replayed through the live landing prediction")
    p.add_argument("log", nargs="?", metavar="LOG_OR_BAG", help="a flight computer's log, or a bag directory")
    p.add_argument("--sim", metavar="ROCKET.yaml", help="the rocket description it flew")
    p.add_argument("--gnss", metavar="TRACK", help="its GNSS track (a log's own, or a bag's /navsat/fix, otherwise)")
    p.add_argument("--kind", help="the log's format, where it is not recognised (rocket-sim logs identify)")
    p.add_argument("--columns", metavar="MAP.yaml", help="a column map for the log")
    p.add_argument("--forecast", metavar="PROFILE", help="weather (default: the description's launch.weather)")
    p.add_argument("--wind-model", metavar="MODEL", help="wind uncertainty model (default: the shipped one)")
    p.add_argument("--uncertainty", metavar="FILE", help="parameter uncertainty: fleet (default), paper or a file")
    p.add_argument("--fleet", nargs="?", const=True, metavar="FLEET.yaml",
                   help="replay the fleet's tracked flights, each learned from the others (default: the shipped fleet)")
    p.add_argument("--flights", metavar="NAMES", help="with --fleet: only these, comma-separated")
    p.add_argument("--rate", type=bounded(float, 0.01, 20.0), default=1.0, help="predictions per second (default 1)")
    p.add_argument("--n-ascent", type=bounded(int, 10, 100000), help="flights a prediction flies before the apogee "
                   "(default: rocket_sim.stochastic.live.N_ASCENT, 200)")
    p.add_argument("--n-descent", type=bounded(int, 10, 100000), help="after it (default N_DESCENT, 100)")
    p.add_argument("--seed", type=bounded(int, 0, 2**63 - 1), default=1)
    p.add_argument("--out", default="out/predict", help="live.json and a plot per flight (default out/predict)")
    p.add_argument("--json", action="store_true", help="print the replays as JSON")
    p.set_defaults(func=predict)

