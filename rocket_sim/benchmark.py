"""``rocket-sim bench``: wall time of one full flight of the demo rocket and derivative throughput.

Figures, not assertions: the README quotes what this prints on the project's machine.
"""
import os
import platform
import statistics
import time

import numpy as np

from rocket_sim.core.atmosphere import Atmosphere
from rocket_sim.core.rocket_model import RocketModel
from rocket_sim.flight.scenarios import fly
from rocket_sim.io.config import default_rocket_path, load_rocket


def _time(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - t0)
    return times, value


def run(repeats=20):
    config = load_rocket(default_rocket_path())
    atmosphere = Atmosphere(config.site.altitude)
    fly(config, atmosphere)  # warm caches (standard atmosphere table, imports)
    times, result = _time(lambda: fly(config, atmosphere), repeats)
    nfev = sum(seg.solution.nfev for body in result.bodies.values() for seg in body.segments)
    steps = sum(seg.solution.nsteps for body in result.bodies.values() for seg in body.segments)
    with_outputs, _ = _time(lambda: fly(config, atmosphere).summary(), max(3, repeats // 4))

    model = RocketModel(config.rocket, atmosphere)
    q = np.array([np.cos(0.05), np.sin(0.05), 0.0, 0.0])
    y = model.state([0.0, 10.0, 500.0], q, [5.0, 20.0, 200.0], [0.1, -0.2, 3.0], t=1.0)
    n = 20000
    t0 = time.perf_counter()
    for _ in range(n):
        model(1.0, y)
    per_eval = (time.perf_counter() - t0) / n

    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"numpy {np.__version__}")
    print(f"rocket: {config.rocket.name} ({default_rocket_path().name}), simple flight, still air, "
          f"rtol {config.integration.rtol:g}, atol {config.integration.atol:g}")
    print(f"full flight (ascent + descent): median {statistics.median(times) * 1e3:.1f} ms, "
          f"min {min(times) * 1e3:.1f} ms over {repeats} runs")
    print(f"  with time-history outputs and summary: median {statistics.median(with_outputs) * 1e3:.1f} ms")
    print(f"  {steps} accepted steps, {nfev} derivative evaluations, "
          f"{nfev / statistics.median(times):,.0f} evaluations/s inside the integrator")
    print(f"6-DOF rocket derivative alone: {per_eval * 1e6:.1f} us, {1 / per_eval:,.0f} evaluations/s")
    return 0


def run_montecarlo(n=1000, workers=2, tolerance=None):
    """Flights per second of full stochastic flights (default wind model, Table 7 sigmas)."""
    import resource
    import tempfile

    from rocket_sim.io.wind_pairs import default_wind_model_path, load_wind_model
    from rocket_sim.stochastic import montecarlo as mc
    from rocket_sim.stochastic.sampling import parse_sigmas

    tolerance = tolerance or mc.MC_TOLERANCE
    config = mc.with_tolerance(load_rocket(default_rocket_path()), tolerance)
    spec = mc.MonteCarloSpec(config, n, 1, parse_sigmas([]), None, load_wind_model(default_wind_model_path()))
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"numpy {np.__version__}")
    print(f"rocket: {config.rocket.name}, full flights (ascent and descent), default wind model, Table 7 sigmas, "
          f"rtol = atol = {tolerance:g}")
    repeats = 3 if n <= 5000 else 1  # this machine's timings scatter by 10-15 % from run to run
    with tempfile.TemporaryDirectory() as tmp:
        walls, result = _time(lambda: mc.run(spec, tmp, workers=workers), repeats)
        wall = statistics.median(walls)
        print(f"Monte Carlo, {n} flights, {workers} worker processes: {wall:.2f} s, {n / wall:.1f} flights/s "
              f"({result.summary['n_failed']} failed; median of {repeats}, best {n / min(walls):.1f} flights/s)")
        if n <= 5000:
            rates = []
            for size in (500, 1000, 2000, 4000):
                one = mc.MonteCarloSpec(config, size, 1, spec.sigmas, None, spec.wind_model)
                t0 = time.perf_counter()
                mc.run(one, tmp, workers=1, chunk_size=size)
                rates.append(f"{size}: {size / (time.perf_counter() - t0):.0f}")
            print(f"  one process, one batch of (flights: flights/s) {', '.join(rates)}")
    k = 20
    t0 = time.perf_counter()
    for i in range(k):
        mc.rerun(spec, i)
    scalar = (time.perf_counter() - t0) / k
    print(f"  the same stochastic flights one at a time (single-flight engine): {scalar * 1e3:.0f} ms each, "
          f"{1 / scalar:.1f} flights/s")
    print("  batched 6-DOF derivative, in flight: " + ", ".join(
        f"{us:.0f} us a call for {k} ({us / k:.2f} us a rocket)" for k, us in _batch_derivative(spec, (1, 100, 1000))))
    rss = max(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
    print(f"  peak resident memory of one process: {rss / 1024:.0f} MiB")
    return 0


def _batch_derivative(spec, sizes):
    """(size, microseconds a call) of the batch engine's rocket derivative, rockets 2 s into flight
    (standard atmosphere, the spec's winds)."""
    from rocket_sim.core.batch_models import BatchAtmosphere, BatchRocketModel
    from rocket_sim.stochastic.batch_flight import row_parameters

    draws = [spec.draw(i) for i in range(max(sizes))]
    params, grid = row_parameters(draws, spec.config, spec.forecast, spec.wind_model)
    model = BatchRocketModel(spec.config.rocket, BatchAtmosphere(Atmosphere(spec.config.site.altitude), grid, params.wind), params)
    rng = np.random.default_rng(0)
    out = []
    for k in sizes:
        rows = np.arange(k)
        q = np.tile([np.cos(0.05), np.sin(0.05), 0.0, 0.0], (k, 1))
        y = model.state(np.tile([0.0, 10.0, 500.0], (k, 1)), q, rng.normal([5.0, 20.0, 200.0], 1.0, (k, 3)),
                        np.tile([0.1, -0.2, 60.0], (k, 1)), np.full(k, 2.0), rows)
        times, _ = _time(lambda: model(np.full(k, 2.0), y, rows), max(20, 20000 // k))
        out.append((k, statistics.median(times) * 1e6))
    return out


LOSS_FACTORS = (10.0, 20.0, 50.0, 0.0)


def _record(mode, factor, bag, env):
    """Fly once at real-time factor ``factor`` (0: as fast as possible) with a recorder, through
    ``rocket-sim launch`` or with the two nodes started by hand; returns (samples published, factor
    reached, {topic: messages recorded})."""
    import re
    import signal
    import subprocess
    import sys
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


def run_ros(real_time=True):
    """Bag export speed; messages lost per topic at 10x, 20x, 50x and as fast as possible, through
    ``rocket-sim launch`` and with the nodes started by hand; flight_sim's publish-period jitter at
    real-time factor 1 and 100 Hz."""
    import re
    import subprocess
    import sys
    import tempfile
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
            worst = max(lost, key=lost.get)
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
