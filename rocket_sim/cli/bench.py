"""``rocket-sim bench``: wall times of single flights, Monte Carlo throughput, compile and start-up
times, and (``--ros``) the ROS graph's bag figures.

Figures, not assertions: docs/performance.md quotes what this prints on the project's machine.
"""
from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import replace

import numpy as np

from rocket_sim.cli.common import bounded
from rocket_sim.core.atmosphere import Atmosphere
from rocket_sim.core.rocket import FlightConfig
from rocket_sim.core.rocket_model import STATE_SIZE
from rocket_sim.core.tables import Table
from rocket_sim.flight.blocks import Flight, pad_state
from rocket_sim.flight.program import run_program
from rocket_sim.flight.scenarios import fly, scenario_program
from rocket_sim.io.config import default_rocket_path, load_rocket
from rocket_sim.io.flights import CsvSink, iter_landings
from rocket_sim.io.profile import default_forecast_path, load_atmosphere, load_forecast


def _time(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - t0)
    return times, value


def _machine():
    import numba
    return (f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"numpy {np.__version__}, numba {numba.__version__}")


def _kernel_flight(config, atmosphere, scenario=None):
    """A function flying one flight in the compiled kernel alone (packed once, no record), as each
    flight of a Monte Carlo run is flown, and the full ``fly`` call with its record."""
    name = scenario or config.scenario or "simple"
    program, configs, firsts = scenario_program(config, name)
    flight = Flight.pack(configs, atmosphere.air(), config.tower)
    pi, pf = program.arrays()
    first = program.index(firsts["rocket"])
    t0, y0 = pad_state(flight)
    integ = config.integration
    none = (np.zeros(0), np.zeros((0, STATE_SIZE)), np.zeros(0, dtype=np.int64))
    logs = (np.zeros(64, dtype=np.int64), np.zeros(64, dtype=np.int64), np.zeros(64), np.zeros((64, STATE_SIZE)))

    def kernel():
        return run_program(pi, pf, first, t0, y0, flight.cfgs, flight.floats, flight.headers, flight.air.thermo,
                           flight.air.wind, name == "parachute_failure", 1.0, integ.rtol, integ.atol, integ.max_step,
                           integ.max_time, integ.max_altitude, integ.max_steps, *none, *logs)
    return kernel


def _derivative_ns(config, atmosphere, evaluations=200_000):
    """Nanoseconds a derivative evaluation takes on one thread, in a compiled loop, at the middle of
    the ascent's first free-flight segment (the median of 5 loops)."""
    from numba import njit

    from rocket_sim.core.rocket_model import FREE, MODE, derivative

    @njit
    def loop(n, t, y, cfg, floats, headers, thermo, wind):
        dy, aux, total = np.zeros(y.size), np.zeros(64), 0.0
        for _ in range(n):
            y[0] += 1e-9  # a new state each time: nothing hoisted out of the loop
            derivative(t, y, cfg, floats, headers, thermo, wind, dy, aux)
            total += dy[9]
        return total

    segment = next(s for s in fly(config, atmosphere).bodies["rocket"].segments if s.phase in ("powered", "coast"))
    k = segment.solution.t.size // 2
    program, configs, _ = scenario_program(config, "simple")
    flight = Flight.pack(configs, atmosphere.air(), config.tower)
    cfg = flight.cfgs[0].copy()
    cfg[MODE] = FREE
    args = (float(segment.solution.t[k]), segment.solution.y[k].copy(), cfg, flight.floats, flight.headers,
            flight.air.thermo, flight.air.wind)
    loop(10, *args)
    times, _ = _time(lambda: loop(evaluations, *args), 5)
    return statistics.median(times) / evaluations * 1e9


def _cant_steps(config, atmosphere, repeats):
    """Steps a flight in the embedded forecast with the fins canted as the Monte Carlo's Table 7 noise
    cants them (sigma 0.5 deg), at three tolerances: what the rolling attitude costs."""
    print("  fin cant: steps at rtol 1e-4 / 1e-5 / 1e-6, kernel ms at 1e-5")
    for degrees in (0.0, 0.5, 1.0):
        rocket = replace(config.rocket, geometry=replace(config.rocket.geometry, eta=math.radians(degrees)))
        steps, ms = [], None
        for rtol in (1e-4, 1e-5, 1e-6):
            canted = replace(config, rocket=rocket, integration=replace(config.integration, rtol=rtol, atol=rtol))
            kernel = _kernel_flight(canted, atmosphere)
            times, out = _time(kernel, repeats)
            steps.append(out[5])
            ms = statistics.median(times) * 1e3 if rtol == 1e-5 else ms
        print(f"    {degrees:.1f} deg: {' / '.join(str(k) for k in steps)} steps, {ms:.2f} ms")


def table_driven_case() -> tuple[FlightConfig, Atmosphere]:
    """NDRT 2020 flown ballistically (its parachutes failed) off an 85 deg rail in its ERA5 wind, from
    tables: C_N(alpha, Mach), X_cp(Mach), the motor's 212-row mass table."""
    config = load_rocket(default_rocket_path().parent / "ndrt_2020.yaml")
    aero = config.rocket.aero
    x_cp = Table({"mach": aero.x_cp.grids[aero.x_cp.axis_names.index("mach")]}, aero.x_cp.values[0])
    rocket = replace(config.rocket, aero=replace(aero, x_cp=x_cp))
    config = replace(config, rocket=rocket, tower=replace(config.tower, elevation=np.radians(85.0)))
    return config, load_atmosphere(config.weather, config.site)


def _start_up(code, cache_dir):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir))
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], env=env, check=True, capture_output=True)
    return time.perf_counter() - t0


def compile_kernels() -> int:
    """Compile (or load from numba's cache) every kernel a user meets: a single flight, and the Monte
    Carlo engine for one body and for two stages; prints how long it took."""
    from rocket_sim.stochastic import montecarlo as mc
    from rocket_sim.stochastic.sampling import parse_sigmas
    t0 = time.perf_counter()
    config = load_rocket(default_rocket_path())
    fly(config)
    two_stage = load_rocket(default_rocket_path().parent / "two_stage_example.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        for c in (config, two_stage):
            mc.run(mc.MonteCarloSpec(mc.with_tolerance(c, mc.MC_TOLERANCE), 4, 1, parse_sigmas([])), CsvSink(tmp))
    print(f"flight kernels compiled or loaded from the cache in {time.perf_counter() - t0:.1f} s")
    return 0


def run(repeats: int = 20) -> int:
    config = load_rocket(default_rocket_path())
    print(_machine())
    still = Atmosphere(config.site.altitude)
    forecast = Atmosphere(config.site.altitude, load_forecast(default_forecast_path(), config.site))
    print(f"rocket: {config.rocket.name} ({default_rocket_path().name}), simple flight, "
          f"rtol {config.integration.rtol:g}, atol {config.integration.atol:g}")
    for label, atmosphere in (("still air", still), ("embedded forecast", forecast)):
        kernel = _kernel_flight(config, atmosphere)
        kernel()
        times, (status, _, _, _, _, steps, nfev) = _time(kernel, repeats)
        full, result = _time(lambda a=atmosphere: fly(config, a), max(3, repeats // 4))
        outputs, _ = _time(lambda a=atmosphere: fly(config, a).summary(), 3)
        print(f"  {label}: kernel {statistics.median(times) * 1e3:.2f} ms a flight (median of {repeats}; "
              f"{steps} steps, {nfev} derivative evaluations, {nfev / statistics.median(times) / 1e6:.2f} M/s); "
              f"fly() with its record {statistics.median(full) * 1e3:.1f} ms, and its time histories and summary "
              f"{statistics.median(outputs) * 1e3:.0f} ms")
    print(f"  one derivative evaluation (mid-ascent, embedded forecast, one thread): "
          f"{_derivative_ns(config, forecast):.0f} ns")
    _cant_steps(config, forecast, repeats)
    table, atmosphere = table_driven_case()
    kernel = _kernel_flight(table, atmosphere, "parachute_failure")
    kernel()
    times, (status, *_, steps, nfev) = _time(kernel, repeats)
    full, _ = _time(lambda: fly(table, atmosphere, scenario="parachute_failure"), max(3, repeats // 4))
    print(f"table-driven: {table.rocket.name} off an 85 deg rail in ERA5 wind, ballistic descent, C_N(alpha, Mach), "
          f"X_cp(Mach), mass table: kernel {statistics.median(times) * 1e3:.2f} ms ({steps} steps), "
          f"fly() {statistics.median(full) * 1e3:.1f} ms")
    code = ("from rocket_sim import fly, load_rocket, default_rocket_path; "
            "fly(load_rocket(default_rocket_path()))")
    mc_code = ("from rocket_sim.stochastic import montecarlo as mc; from rocket_sim import load_rocket, "
               "default_rocket_path; from rocket_sim.stochastic.sampling import parse_sigmas; "
               "from rocket_sim.stochastic.sinks import MemorySink; "
               "mc.run(mc.MonteCarloSpec(load_rocket(default_rocket_path()), 50, 1, parse_sigmas([])), MemorySink())")
    with tempfile.TemporaryDirectory() as cache:
        first = _start_up(code, cache)
        cached = _start_up(code, cache)
        mc_first = _start_up(mc_code, cache)
        mc_cached = _start_up(mc_code, cache)
    print(f"start-up, a process that imports rocket_sim and flies one flight: {first:.1f} s with an empty numba "
          f"cache (compiling; the first run after install), {cached:.2f} s from the cache")
    print(f"  and one that runs a 50-flight Monte Carlo (the parallel engine): {mc_first:.1f} s compiling, "
          f"{mc_cached:.2f} s from the cache")
    return 0


def run_montecarlo(n: int = 1000, workers: int = 2, tolerance: float | None = None) -> int:
    """Flights per second of full stochastic flights (the embedded forecast and wind model, Table 7
    sigmas), and the memory they take."""
    import resource

    from rocket_sim.io.wind_pairs import default_wind_model_path, load_wind_model
    from rocket_sim.stochastic import montecarlo as mc
    from rocket_sim.stochastic.sampling import parse_sigmas
    from rocket_sim.stochastic.sinks import MemorySink

    tolerance = tolerance or mc.MC_TOLERANCE
    config = mc.with_tolerance(load_rocket(default_rocket_path()), tolerance)
    forecast = load_forecast(default_forecast_path(), config.site)
    spec = mc.MonteCarloSpec(config, n, 1, parse_sigmas([]), forecast, load_wind_model(default_wind_model_path()))
    print(_machine())
    print(f"rocket: {config.rocket.name}, full flights (ascent and descent), embedded forecast and wind model, "
          f"Table 7 sigmas, rtol = atol = {tolerance:g}")
    mc.run(replace(spec, n=20), MemorySink(), workers=workers)  # compiled or loaded from the cache
    repeats = 3 if n <= 5000 else 1
    with tempfile.TemporaryDirectory() as tmp:
        walls, result = _time(lambda: mc.run(spec, CsvSink(tmp), workers=workers), repeats)
        steps = np.concatenate([b[:, 0] for b in iter_landings(result.sink.path, columns=("steps",),
                                                               landed_only=False)])
    wall = statistics.median(walls)
    print(f"Monte Carlo, {n} flights, {workers} threads: {wall:.2f} s, {n / wall:,.0f} flights/s "
          f"({result.summary['n_failed']} failed; median of {repeats}, best {n / min(walls):,.0f} flights/s)")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(f"  peak resident memory: {rss / 1024:.0f} MiB (chunks of {mc.BATCH_SIZE} flights)")
    per_step = wall * workers / steps.sum()
    floor = stability_floor(config, Atmosphere(0.0, forecast))
    print(f"  {steps.mean():.0f} steps a flight on average, {per_step * 1e6:.1f} us a step on one thread; "
          f"{workers / (3000 * per_step):.0f} steps a flight would give 3,000 flights/s")
    print(f"  the nominal flight's weathercock mode turns {floor['radians']:.0f} rad in its {floor['ascent_s']:.1f} s "
          f"ascent (up to {floor['max_rad_s']:.1f} rad/s): an explicit Runge-Kutta method of this order needs "
          f"{floor['steps']:.0f} steps just to stay stable (h |lambda| <= {RK_STABILITY:g}), with no accuracy at all")
    return 0


REFERENCE_TOLERANCE = 1e-10


def run_accuracy(n: int = 1000, tolerance: float | None = None) -> int:
    """Every flight of an n-flight Monte Carlo run at ``tolerance`` against the same flight (the same
    draws) at rtol = atol = 1e-10: what a range safety officer reads (issue #26's bounds: every
    landing within 5 m, every apogee within 1 m, the ellipse's axes within 1 %)."""
    from rocket_sim.io.wind_pairs import default_wind_model_path, load_wind_model
    from rocket_sim.stochastic import montecarlo as mc
    from rocket_sim.stochastic.sampling import parse_sigmas

    tolerance = tolerance or mc.MC_TOLERANCE
    config = load_rocket(default_rocket_path())
    forecast = load_forecast(default_forecast_path(), config.site)
    wind = load_wind_model(default_wind_model_path())
    print(_machine())
    runs = {}
    for tol in (tolerance, REFERENCE_TOLERANCE):
        spec = mc.MonteCarloSpec(mc.with_tolerance(config, tol), n, 1, parse_sigmas([]), forecast, wind)
        walls, runs[tol] = _time(lambda s=spec: mc.run_chunk(s, range(n)), 1)
        print(f"  rtol {tol:g}: {n} flights in {walls[0]:.1f} s, {runs[tol]['steps'].mean():.0f} steps a flight")
    a, b = runs[tolerance], runs[REFERENCE_TOLERANCE]
    both = (a["status"] == 0) & (b["status"] == 0)
    miss = np.hypot(a["landing_east_m"] - b["landing_east_m"], a["landing_north_m"] - b["landing_north_m"])[both]
    apogee = np.abs(a["apogee_m"] - b["apogee_m"])[both]

    def axes(run):
        return np.sqrt(np.linalg.eigvalsh(np.cov(run["landing_east_m"][both], run["landing_north_m"][both])))
    ratio = axes(a) / axes(b) - 1
    print(f"rtol {tolerance:g} against {REFERENCE_TOLERANCE:g}, {both.sum()} flights landed in both: landing "
          f"{np.median(miss):.3f} m median, {miss.max():.3f} m at most (bound 5); apogee {np.median(apogee):.4f} m "
          f"median, {apogee.max():.4f} m at most (bound 1); ellipse axes {100 * ratio[0]:+.3f} %, "
          f"{100 * ratio[1]:+.3f} % (bound 1 %)")
    return 0


RK_STABILITY = 2.83
"""The imaginary-axis extent of the stability region of a fourth-order Runge-Kutta method (2 sqrt 2;
Fehlberg's fourth-order solution propagates)."""


def stability_floor(config: FlightConfig, atmosphere: Atmosphere) -> dict:
    """The pitch (weathercocking) mode of the nominal flight, omega = sqrt(C_N_alpha q A (X_cp - X_cm) /
    I) along its ascent: its integral (rad), the ascent's duration (s), the largest omega (rad/s) and the
    steps an explicit method needs to keep h omega within its stability region."""
    from rocket_sim.flight.result import OUTPUT_COLUMNS
    body = fly(config, atmosphere).bodies["rocket"]
    history, _ = body.history()
    col = {name: history[:, k] for k, name in enumerate(OUTPUT_COLUMNS)}
    up = col["t"] <= body.event("apogee").t
    rocket, alpha = config.rocket, 0.01
    omega = []
    for t, z, mach, vx, vy, vz in zip(*(col[c][up] for c in ("t", "z", "mach", "vx", "vy", "vz"))):
        rho = atmosphere(z)[0]
        (_, x_cm, i_t, *_), _ = rocket.mass_properties(t)
        point = {"alpha": alpha, "mach": mach, "re": 1e7}
        stiffness = (float(rocket.aero.c_n(point)) / alpha * 0.5 * rho * (vx * vx + vy * vy + vz * vz)
                     * rocket.geometry.a_rb * (float(rocket.aero.x_cp(point)) - x_cm) / i_t)
        omega.append(math.sqrt(max(stiffness, 0.0)))
    radians = float(np.trapezoid(omega, col["t"][up]))
    return {"radians": radians, "ascent_s": float(col["t"][up][-1]), "max_rad_s": max(omega),
            "steps": radians / RK_STABILITY}


LOSS_FACTORS = (10.0, 20.0, 50.0, 0.0)


def _record(mode, factor, bag, env):
    """Fly once at real-time factor ``factor`` (0: as fast as possible) with a recorder, through
    ``rocket-sim launch`` or with the two nodes started by hand; returns (samples published, factor
    reached, {topic: messages recorded})."""
    import re
    import signal
    from pathlib import Path

    from rosbags.rosbag2 import Reader

    from rocket_sim.ros.launch import package_share

    bin_dir = Path(sys.executable).parent
    if mode == "launch":
        out = subprocess.run([str(bin_dir / "rocket-sim"), "launch",
                              str(package_share("rocket_sim") / "launch_configs" / "sim.launch.yaml"),
                              f"bag:={bag}", f"real_time_factor:={factor}"], capture_output=True, text=True, env=env,
                             timeout=900)
        text = out.stdout + out.stderr
    else:
        recorder = subprocess.Popen([str(bin_dir / "recorder"), "--ros-args", "-p", f"bag:={bag}"], env=env,
                                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        sim = subprocess.run([str(bin_dir / "flight_sim"), "--ros-args", "-p", f"real_time_factor:={factor}",
                              "-p", "weather_timeout:=0.0", "-p", "wait_for_subscribers:=1"],
                             capture_output=True, text=True, env=env, timeout=900)
        recorder.send_signal(signal.SIGINT)
        text = sim.stdout + sim.stderr + recorder.communicate(timeout=60)[0]
    line = re.search(r"published (\d+) samples of [\d.]+ s in [\d.]+ s \(([\d.]+|inf)x real time\)", text)
    if not line:
        raise RuntimeError(f"{mode} at {factor:g}x: flight_sim did not report what it published:\n{text[-3000:]}")
    counts = {}
    with Reader(bag) as reader:
        for connection in reader.connections:
            counts[connection.topic] = counts.get(connection.topic, 0) + connection.msgcount
    return int(line.group(1)), float(line.group(2)), counts


def run_ros(real_time: bool = True) -> int:
    """Bag export speed; messages lost per topic at 10x, 20x, 50x and as fast as possible, through
    ``rocket-sim launch`` and with the nodes started by hand; flight_sim's publish-period jitter at
    real-time factor 1 and 100 Hz."""
    import re
    from pathlib import Path

    from rocket_sim.ros.export import export_bag
    from rocket_sim.ros.messages import TOPICS, absolute

    config = load_rocket(default_rocket_path())
    result = fly(config)
    flight_time = result.summary()["flight_time_s"]
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        export_bag(result, config.site, Path(tmp) / "bag", 100.0)
        wall = time.perf_counter() - t0
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    print(f"bag of a full flight ({flight_time:.1f} s, 100 Hz, 8 topics) written without DDS in {wall:.2f} s: "
          f"{flight_time / wall:.1f}x real time")
    env = dict(os.environ, FASTDDS_BUILTIN_TRANSPORTS="SHM", ROS_DOMAIN_ID=str(os.getpid() % 80 + 10))
    telemetry = [absolute(t) for key, t in TOPICS.items() if key != "events"]
    print("messages lost per topic (recorder against flight_sim at 100 Hz; 7 telemetry topics and 8 events):")
    for mode in ("launch", "by hand"):
        for factor in LOSS_FACTORS:
            with tempfile.TemporaryDirectory() as tmp:
                published, reached, counts = _record(mode, factor, Path(tmp) / "bag", env)
            lost = {topic: published - counts.get(topic, 0) for topic in telemetry}
            events_lost = 8 - counts.get(absolute(TOPICS["events"]), 0)
            asked = f"{factor:g}x" if factor else "max"
            worst = max(lost, key=lambda topic: lost[topic])
            print(f"  {mode:<8} asked {asked:>4}, reached {reached:6.1f}x: {sum(lost.values())} of "
                  f"{published * len(telemetry)} telemetry messages lost (worst {worst}: {lost[worst]}), "
                  f"{events_lost} of 8 events lost")
            sys.stdout.flush()
    if not real_time:
        return 0
    exe = str(Path(sys.executable).parent / "flight_sim")
    out = subprocess.run([exe, "--ros-args", "-p", "real_time_factor:=1.0", "-p", "publish_rate:=100.0",
                          "-p", "weather_timeout:=0.0"], capture_output=True, text=True, env=env)
    line = re.search(r"jitter: p50 ([\d.]+) ms, p99 ([\d.]+) ms over (\d+)", out.stdout + out.stderr)
    if line:
        print(f"flight_sim at real-time factor 1, 100 Hz: publish-period jitter p50 {line.group(1)} ms, "
              f"p99 {line.group(2)} ms over {line.group(3)} periods")
    else:
        print("flight_sim did not report its jitter:\n" + out.stdout[-2000:] + out.stderr[-2000:])
    return 0


def run_live(repeats: int = 3, factor: float = 10.0) -> int:
    """Seconds a live landing prediction takes at the default sizes (all threads, and the node's one),
    from states along the demo rocket's flight in the embedded forecast: the preflight one, then the
    coast, the apogee, under the drogue and under the main."""
    import numba

    from rocket_sim.io.profile import default_forecast_path, load_forecast
    from rocket_sim.io.uncertainty import resolve_uncertainty
    from rocket_sim.io.wind_pairs import default_wind_model_path, load_wind_model
    from rocket_sim.stochastic.live import LivePredictor
    from rocket_sim.stochastic.tracking import COAST, DESCENT, Estimate
    config = load_rocket(default_rocket_path())
    forecast = load_forecast(default_forecast_path(), config.site)
    uncertainty, _ = resolve_uncertainty(None)
    wind = load_wind_model(default_wind_model_path())
    history, _ = fly(config, Atmosphere(config.site.altitude, forecast)).bodies["rocket"].history()
    predictor = LivePredictor(config, forecast, wind, uncertainty.sigmas, uncertainty.means)
    predictor.preflight()  # kernels loaded before anything is timed
    print(_machine())
    times, _ = _time(lambda: LivePredictor(config, forecast, wind, uncertainty.sigmas, uncertainty.means).preflight(),
                     repeats)
    print(f"live prediction, default sizes (demo rocket, embedded forecast), median of {repeats}:")
    print(f"  preflight ({predictor.n_ascent} flights from the pad): {statistics.median(times):.3f} s")
    apogee = float(history[np.argmax(history[:, 3]), 0])
    for label, t in (("coast, 10 s", 10.0), ("apogee", apogee + 1.0), ("under the drogue, 80 s", 80.0),
                     ("under the main, 150 s", 150.0)):
        x = np.zeros(9)
        x[:6] = [np.interp(t, history[:, 0], history[:, k]) for k in range(1, 7)]
        estimate = Estimate(t, x, np.diag([25.0, 25.0, 25.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]),
                            COAST if t < apogee else DESCENT, True, float(history[:, 3].max()), apogee)
        cells, every = [], numba.get_num_threads()
        for threads in (every, 1):
            numba.set_num_threads(threads)
            times, prediction = _time(lambda e=estimate: predictor.predict(e), repeats)
            cells.append(f"{statistics.median(times):.3f} s on {threads} thread{'s' * (threads > 1)}")
        numba.set_num_threads(every)
        print(f"  {label} ({len(prediction.points)} flights): {', '.join(cells)}")
    from rocket_sim.ros.live_bench import follow_flight_sim
    run = follow_flight_sim(factor)
    lags = np.array(run["lags_s"]) if run["lags_s"] else np.full(1, np.nan)
    print(f"landing_predictor following flight_sim at {run['factor']:g}x over DDS ({run['flight_s']:.0f} s flight): "
          f"{run['updates']} updates, one per {run['flight_s'] / max(run['updates'], 1):.1f} s of telemetry; "
          f"each {np.median(lags):.2f} s (median), {np.percentile(lags, 90):.2f} s (p90), {lags.max():.2f} s (max) "
          f"of wall time after its telemetry reached this subscriber; landing inside 2 sigma at "
          f"{sum(run['inside'])} of {len(run['inside'])} updates from the apogee")
    return 0


def _bench(args):
    if args.compile:
        return compile_kernels()
    if args.live:
        return run_live(factor=args.real_time_factor)
    if args.sil:
        from rocket_sim.ros.sil_bench import run as run_sil
        return run_sil((args.real_time_factor, 1.0))
    if args.accuracy:
        return run_accuracy(args.accuracy, args.rtol)
    if args.montecarlo:
        return run_montecarlo(args.montecarlo, args.workers, args.rtol)
    if args.ros:
        return run_ros(real_time=not args.no_jitter)
    return run(repeats=args.repeats)


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="print performance figures (single flight, or --montecarlo N)")
    p.add_argument("--repeats", type=bounded(int, 1, 10_000), default=20)
    p.add_argument("--montecarlo", type=bounded(int, 1, 10_000_000), metavar="N",
                   help="instead: flights/s of N stochastic flights")
    p.add_argument("--ros", action="store_true", help="instead: bag export speed, messages lost at 10x, 20x, 50x "
                                                       "and as fast as possible, flight_sim jitter (6 min)")
    p.add_argument("--no-jitter", action="store_true", help="with --ros: skip the 3-minute real-time jitter run")
    p.add_argument("--compile", action="store_true", help="instead: compile the flight kernels (setup does it)")
    p.add_argument("--live", action="store_true", help="instead: seconds a live landing prediction takes along a "
                                                        "flight, and the node following flight_sim at 10x (needs rclpy)")
    p.add_argument("--sil", action="store_true", help="instead: flight_sim in the loop with avionics_example, in "
                                                       "lockstep, at --real-time-factor and at 1x (4 min; needs rclpy)")
    p.add_argument("--accuracy", type=bounded(int, 2, 1_000_000), metavar="N",
                   help="instead: N Monte Carlo flights at --rtol against the same flights at rtol 1e-10 (landing, "
                        "apogee, ellipse)")
    p.add_argument("--workers", type=bounded(int, 1, 1024), default=2)
    p.add_argument("--real-time-factor", type=bounded(float, 0.5, 100.0), default=10.0,
                   help="with --live or --sil: flight_sim's speed (default 10)")
    p.add_argument("--rtol", type=bounded(float, 1e-12, 0.1),
                   help="Monte Carlo tolerance (default that of rocket-sim montecarlo)")
    p.set_defaults(func=_bench)
