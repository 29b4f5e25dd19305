"""``rocket-sim wind``: the wind uncertainty model fitted from profile pairs (``fit``), learned from a
fleet's descent tracks (``learn``), and sampled (``sample``, the paper's Figure 13)."""
from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from rocket_sim.cli.common import add_fleet_command, fleet_argument
from rocket_sim.io.errors import InputError
from rocket_sim.io.wind_pairs import (
    default_wind_model_path,
    differences,
    load_wind_model,
    parse_pair,
    read_pair_list,
    save_wind_model,
)
from rocket_sim.stochastic.wind_model import fit


def _grid(text):
    """Heights (m) of a START:STOP:STEP argument, STOP included."""
    try:
        start, stop, step = (float(v) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected START:STOP:STEP in metres, got '{text}'") from None
    if not (step > 0 and stop > start):
        raise argparse.ArgumentTypeError(f"expected STEP > 0 and STOP > START, got '{text}'")
    return np.arange(start, stop + step / 2, step)


def basis_count(text: str) -> int:
    value = int(text)
    if value < 2:
        raise argparse.ArgumentTypeError(f"at least 2 basis functions, got {value}")
    return value


def wind_fit(args: argparse.Namespace) -> int:
    pairs = [parse_pair(p) for p in args.pairs] + (read_pair_list(args.pair_list) if args.pair_list else [])
    if len(pairs) < 2:
        raise InputError("wind fit", "", f"at least two forecast/measured pairs are needed, got {len(pairs)}")
    heights = args.grid
    # A model is for one lead time (Section 4.2.2): forecast errors grow with it, and pooling lead
    # times would give a model right for none of them.
    leads = sorted({lead for _, _, lead in pairs if lead is not None})
    lead_time = args.lead_time
    if lead_time is None and len(leads) > 1:
        raise InputError("wind fit", "lead_time_h", f"the pairs have {len(leads)} lead times "
                         f"({', '.join(f'{v:g}' for v in leads)} h): choose one with --lead-time")
    if lead_time is None and leads:
        lead_time = leads[0]
    d = differences(pairs, heights, args.site_altitude, lead_time)
    used = len(next(iter(d.values())))
    if used < 2:
        raise InputError("wind fit", "", f"fewer than two pairs have lead time {lead_time} h")
    model = fit(d, heights, n_basis=args.basis, lead_time_h=lead_time or 0.0,
                description=f"fitted by rocket-sim wind fit from {used} pairs at lead time {lead_time or 0:g} h")
    print(f"{used} of {len(pairs)} pairs used (lead time {lead_time or 0:g} h)")
    save_wind_model(model, args.output)
    for name, c in model.components.items():
        print(f"{name}: {c.iterations} EM iterations ({'converged' if c.converged else 'not converged'}), "
              f"noise sd {c.beta ** -0.5:.3f} m/s, log-likelihood {c.log_likelihood[-1]:.2f}")
    print(f"wrote {args.output}")
    return 0


def wind_sample(args: argparse.Namespace) -> int:
    model = load_wind_model(args.model or default_wind_model_path())
    samples = model.sample(np.random.default_rng(args.seed), n=args.n, noise=args.noise)
    if args.plot:
        from rocket_sim.io.plots import plot_wind_samples
        print(f"wrote {plot_wind_samples(model, samples, args.plot)}")
    else:
        print(json.dumps({"heights_m": model.heights.tolist(), **{k: v.tolist() for k, v in samples.items()}}))
    return 0


def wind_learn(args: argparse.Namespace) -> int:
    from rocket_sim.analysis.fleet_wind import learn_no_forecast_model, learn_wind_model
    if args.no_forecast:
        print("fitting the fleet's ERA5 hours against still air", file=sys.stderr)
        model, row = learn_no_forecast_model(fleet_argument(args))
        save_wind_model(model, args.output)
        if args.json:
            print(json.dumps({**row, "output": str(args.output)}, indent=2))
        else:
            print(f"{row['profiles']} hourly profiles; descent tracks against still air ({', '.join(row['tracks'])}): "
                  f"drift chi2/dof {row.get('chi2_per_dof', float('nan')):.2f}\nwrote {args.output}")
        return 0
    print("measuring the wind on the fleet's descent tracks and fitting the ERA5 persistence pairs", file=sys.stderr)
    model, rows = learn_wind_model(fleet_argument(args))
    save_wind_model(model, args.output)
    if args.json:
        print(json.dumps({"leads": rows, "chosen_lead_h": model.lead_time_h, "output": str(args.output)}, indent=2))
    else:
        print(f"{'lead h':>7} {'pairs':>6} {'track drift chi2/dof':>21}")
        for row in rows:
            mark = "  <- chosen" if row["lead_h"] == model.lead_time_h else ""
            print(f"{row['lead_h']:>7g} {row['persistence_pairs']:>6d} {row['chi2_per_dof']:>21.2f}{mark}")
        print(f"wrote {args.output}")
    return 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    wind = sub.add_parser("wind", help="wind uncertainty model: fit from profile pairs, sample").add_subparsers(
        dest="wind_command", required=True)
    p = wind.add_parser("fit", help="fit mu, Sigma and beta from forecast/measured pairs (EM)")
    p.add_argument("pairs", nargs="*", metavar="FORECAST,MEASURED")
    p.add_argument("--pair-list", metavar="CSV", help="CSV with forecast, measured[, lead_time_h] columns")
    p.add_argument("-o", "--output", required=True, metavar="MODEL")
    p.add_argument("--grid", type=_grid, default="0:5000:100", metavar="START:STOP:STEP",
                   help="heights above the site, m (default 0:5000:100)")
    p.add_argument("--basis", type=basis_count, default=12, help="number of Gaussian basis functions (default 12)")
    p.add_argument("--lead-time", type=float,
                   help="forecast lead time (h) to fit; pairs of other lead times are skipped")
    p.add_argument("--site-altitude", type=float, default=0.0, help="m above mean sea level")
    p.set_defaults(func=wind_fit)
    p = wind.add_parser("sample", help="draw difference profiles (Figure 13)")
    p.add_argument("model", nargs="?")
    p.add_argument("-n", type=int, default=20)
    p.add_argument("--seed", type=int, default=1,
                   help="random seed: flight i of seed S is the same in any run (default 1)")
    p.add_argument("--noise", action="store_true")
    p.add_argument("--plot", metavar="PNG")
    p.set_defaults(func=wind_sample)
    p = add_fleet_command(wind, "learn", "fit the wind model to a fleet's real pairs: ERA5 persistence errors, the "
                          "lead chosen by the wind its descent tracks measured", "MODEL", "print the leads tried as JSON",
                          wind_learn)
    p.add_argument("--no-forecast", action="store_true",
                   help="the model of a flight with no forecast: the fleet's ERA5 hours against still air, in no "
                        "particular direction (the shipped no_forecast.json)")
