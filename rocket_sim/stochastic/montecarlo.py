"""The Monte Carlo wrapper (the paper's Figure 10): stochastic inputs, many flights, landing statistics.

Flights are flown in chunks, by the batch engine for single-stage scenarios and one by one otherwise,
in this process, in a pool of worker processes, or on a Dask cluster. Every flight's inputs come from
(seed, index) alone (rocket_sim.stochastic.sampling), so the results do not depend on how the work
is split. Chunks are written to disk as they arrive; statistics come from streaming sums and one more
pass over the written file, so memory does not grow with the number of flights.
"""
import csv
import math
import multiprocessing
import signal
import threading
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from rocket_sim.core.atmosphere import Atmosphere
from rocket_sim.flight.blocks import FlightError
from rocket_sim.flight.scenarios import fly
from rocket_sim.stochastic.batch_flight import BATCH_SCENARIOS, OUTCOME_FIELDS, fly_batch
from rocket_sim.stochastic.sampling import PARAMETERS, draw_flight, flight_atmosphere, perturbed_config, stage_rng
from rocket_sim.stochastic.statistics import LandingAccumulator, mahalanobis_squared

INPUT_FIELDS = tuple(f"xi_{name}" for name in PARAMETERS)
FIELDS = OUTCOME_FIELDS + INPUT_FIELDS
BATCH_SIZE = 4000
"""Default flights per batch: a batch pays about 0.5 s of per-call overhead whatever its size, so one
process flies about 350 flights/s in batches of 500 and 630 in batches of 4000, for about 40 MB more
memory (`rocket-sim bench --montecarlo 1000`, README)."""
MC_TOLERANCE = 1e-4
"""Default rtol = atol of Monte Carlo flights: over 200 flights of the demo rocket the landing points lie
within 0.28 m of those at rtol 1e-9 (README), far inside a dispersion of about 180 m."""


@dataclass
class MonteCarloSpec:
    """Everything that defines a run; flights are reproducible from (spec, index)."""
    config: object
    n: int
    seed: int
    sigmas: dict
    forecast: object = None
    wind_model: object = None
    scenario: str = None
    wind_noise: bool = False
    winds: tuple = None
    """(grid m MSL, {index: (G, 3) wind}): flights' winds supplied from outside (the weather node)."""
    draws: str = "truncated"
    """How scale coefficients are drawn (rocket_sim.stochastic.sampling.DRAWS)."""

    @property
    def scenario_name(self):
        return self.scenario or self.config.scenario or ("two_stage" if self.config.stages else "simple")

    def draw(self, index):
        draw = draw_flight(self.seed, index, self.sigmas, self.config.rocket.recovery.failure_probability,
                           None if self.winds else self.wind_model, self.wind_noise, self.draws)
        if self.winds:
            grid, winds = self.winds
            draw.profile_wind = (grid, winds[index])
        return draw


def _forecast_atmosphere(spec):
    return Atmosphere(spec.config.site.altitude, spec.forecast)


def rerun(spec, index):
    """Fly flight ``index`` of a run alone with the single-flight engine: a FlightResult."""
    draw = spec.draw(index)
    scenario, rng = spec.scenario_name, None
    if scenario not in BATCH_SCENARIOS:
        rng = stage_rng(spec.seed, index)
    elif draw.failed:  # a single stage's deployment was decided with the flight's other inputs
        scenario = "parachute_failure"
    atmosphere = flight_atmosphere(spec.forecast, spec.config.site.altitude, spec.wind_model, draw)
    return fly(perturbed_config(spec.config, draw), atmosphere, scenario=scenario, rng=rng)


def _single(spec, index):
    draw = spec.draw(index)
    row = {name: math.nan for name in OUTCOME_FIELDS}
    row.update(index=index, status=1, failed=float(draw.failed))
    try:
        result = rerun(spec, index)
    except FlightError:
        return row, draw
    s = result.summary()
    apogee = result.bodies[result.main].event("apogee")
    row.update(status=0, failed=float(s["parachute_failed"]), landing_east_m=s["landing_east_m"],
               landing_north_m=s["landing_north_m"], flight_time_s=s["flight_time_s"], apogee_m=s["apogee_m"],
               apogee_east_m=float(apogee.position[0]), apogee_north_m=float(apogee.position[1]),
               time_to_apogee_s=s["time_to_apogee_s"], tower_clear_speed_mps=s["tower_clear_speed_mps"])
    return row, draw


def run_chunk(spec, indices):
    """Outcomes and sampled inputs of the flights ``indices``: dict of FIELDS -> (k,) arrays."""
    indices = list(indices)
    if spec.scenario_name in BATCH_SCENARIOS:
        draws = [spec.draw(i) for i in indices]
        out = fly_batch(spec.config, _forecast_atmosphere(spec), spec.forecast, spec.wind_model, draws,
                        spec.scenario_name)
    else:
        rows, draws = zip(*(_single(spec, i) for i in indices))
        out = {name: np.array([r[name] for r in rows], dtype=float) for name in OUTCOME_FIELDS}
    for name in PARAMETERS:
        out[f"xi_{name}"] = np.array([d.values[name] for d in draws])
    return out


def _chunks(n, size, workers):
    """Equal chunks of at most ``size`` flights, as many as a multiple of ``workers``: a batch runs as
    long as its slowest flight, so unequal chunks would leave a worker idle at the end."""
    count = workers * math.ceil(n / (workers * max(1, size)))
    bounds = [k * n // count for k in range(count + 1)]
    return [range(a, b) for a, b in zip(bounds, bounds[1:]) if b > a]


SCHEDULER_TIMEOUT_S = 5.0


class SchedulerError(ValueError):
    """The Dask scheduler named cannot be reached."""


class Cancelled(Exception):
    """The run was asked to stop."""


_WORKER_SPEC = None
"""The run a pool worker flies chunks of: sent once per worker, so a task is only a range of indices
(tasks carrying the spec could fill the task pipe, and then terminating the pool hangs)."""


def _run_chunk(chunk):
    return run_chunk(_WORKER_SPEC, chunk)


def _worker_init(spec):
    """A worker keeps the run, ends on the pool's SIGTERM even when forked from a ROS node (whose
    handlers it would inherit), leaves Ctrl-C to its parent, and dies with the process that started it
    (Linux), so none outlives a killed node."""
    global _WORKER_SPEC
    _WORKER_SPEC = spec
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        import ctypes
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _results(spec, chunks, workers, scheduler, should_stop=None):
    """Chunk outcomes in chunk order, from wherever they were computed. With ``should_stop`` the
    chunks run in worker processes, polled every 0.2 s: when it returns True the workers are
    terminated at once and Cancelled is raised."""
    if scheduler is not None:
        from dask.distributed import Client
        try:
            client = Client(scheduler, timeout=SCHEDULER_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            raise SchedulerError(f"--scheduler {scheduler}: no Dask scheduler answered within "
                                 f"{SCHEDULER_TIMEOUT_S:g} s ({type(exc).__name__})") from None
        with client:
            futures = client.map(run_chunk, [spec] * len(chunks), chunks, pure=False)
            for future in futures:
                yield future.result()
        return
    if should_stop is None and (workers <= 1 or len(chunks) == 1):
        for chunk in chunks:
            yield run_chunk(spec, chunk)
        return
    # Forking a process that runs other threads (a ROS node's executor and DDS) copies locks they may
    # hold, and a worker can hang before it starts; such a process starts its workers from a clean
    # fork server instead.
    method = "forkserver" if threading.active_count() > 1 else "fork"
    context = multiprocessing.get_context(method)
    if method == "forkserver":
        context.set_forkserver_preload([__name__])
    pool = context.Pool(max(1, min(workers, len(chunks))), initializer=_worker_init, initargs=(spec,))
    try:
        outcomes = pool.imap(_run_chunk, chunks)
        for _ in chunks:
            while True:
                if should_stop is not None and should_stop():
                    raise Cancelled
                try:
                    out = outcomes.next(timeout=0.2)
                    break
                except multiprocessing.TimeoutError:
                    continue
            yield out
    finally:
        pool.terminate()
        pool.join()


@dataclass
class MonteCarloResult:
    summary: dict
    flights_csv: Path


def run(spec, out_dir, chunk_size=BATCH_SIZE, workers=2, scheduler=None, polygon=None, keep_out=None, progress=False,
        on_chunk=None, should_stop=None):
    """Fly the run, streaming every flight to ``out_dir``/flights.csv; returns MonteCarloResult.

    ``on_chunk(completed, total)`` is called as chunks arrive. ``should_stop()`` is polled while they
    are flown; when it returns True the workers are stopped within a fraction of a second and the
    result holds the flights completed so far, with ``summary["cancelled"]`` True."""
    out_dir = Path(out_dir)
    made = not out_dir.exists()
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "flights.csv"
    tmp = path.with_name(path.name + ".part")
    acc = LandingAccumulator(polygon, keep_out)
    chunks = _chunks(spec.n, chunk_size, max(workers, 1))
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=spec.n, unit="flight", desc="Monte Carlo", leave=False)
    try:
        with open(tmp, "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(FIELDS)
            cancelled = False
            try:
                for out in _results(spec, chunks, workers, scheduler, should_stop):
                    acc.add(out)
                    columns = [out[name] for name in FIELDS]
                    writer.writerows(zip(*[[f"{v:.10g}" for v in col] for col in columns]))
                    if bar:
                        bar.update(len(out["index"]))
                    if on_chunk:
                        on_chunk(acc.n, spec.n)
            except Cancelled:
                cancelled = True
        if bar:
            bar.close()
    except BaseException:
        # A run that did not end leaves no file that looks like its result.
        tmp.unlink(missing_ok=True)
        if made and not any(out_dir.iterdir()):
            out_dir.rmdir()
        raise
    tmp.replace(path)
    fraction = None
    if acc.n_landed >= 3:
        mean, cov = acc.mean_cov()
        inside = np.zeros(2)
        for points in iter_landings(path):
            d2 = mahalanobis_squared(points, mean, cov)
            inside += [(d2 <= 1.0).sum(), (d2 <= 4.0).sum()]
        fraction = {"1sigma": inside[0] / acc.n_landed, "2sigma": inside[1] / acc.n_landed}
    summary = acc.summary(fraction)
    summary.update(seed=spec.seed, scenario=spec.scenario_name, sigmas=dict(spec.sigmas), n_requested=spec.n,
                   cancelled=cancelled)
    return MonteCarloResult(summary, path)


def iter_landings(path, chunk=20000, columns=("landing_east_m", "landing_north_m"), landed_only=True):
    """(k, len(columns)) arrays of the landed flights of a flights.csv, ``chunk`` rows at a time."""
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader)
        cols = [header.index(c) for c in columns]
        status = header.index("status")
        block = []
        for row in reader:
            if landed_only and float(row[status]) != 0:
                continue
            block.append([float(row[c]) for c in cols])
            if len(block) >= chunk:
                yield np.array(block)
                block = []
        if block:
            yield np.array(block)


def with_tolerance(config, tolerance):
    return replace(config, integration=replace(config.integration, rtol=tolerance, atol=tolerance))
