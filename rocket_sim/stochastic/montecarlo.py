"""The Monte Carlo wrapper (the paper's Figure 10): stochastic inputs, many flights, landing statistics.

Flights are flown in chunks by the compiled flight program (every flight of a chunk in parallel
threads, rocket_sim.stochastic.engine), in this process, in a pool of worker processes, or on a Dask
cluster. Every flight's inputs come from
(seed, index) alone (rocket_sim.stochastic.sampling), so the results do not depend on how the work
is split. Chunks go to the sink the caller gives (rocket_sim.stochastic.sinks) as they arrive;
statistics come from streaming sums and one more pass over what was written, so with a file sink
memory does not grow with the number of flights.
"""
from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from rocket_sim.core.atmosphere import Air, Atmosphere
from rocket_sim.core.constants import gravity_model
from rocket_sim.core.rocket import FlightConfig
from rocket_sim.flight.blocks import Flight
from rocket_sim.flight.program import STATUS_NAMES
from rocket_sim.flight.result import FlightResult
from rocket_sim.flight.scenarios import SCENARIOS, deployment_fails, fly, scenario_program
from rocket_sim.stochastic.engine import BODY_FIELDS, run_flights
from rocket_sim.stochastic.sampling import PARAMETERS, FlightDraw, draw_flight, stage_rng, stochastic_wind
from rocket_sim.stochastic.sinks import Sink
from rocket_sim.stochastic.statistics import ADDED, LandingAccumulator, mahalanobis_squared

OUTCOME_FIELDS = ("index", "status", "failed", "landing_east_m", "landing_north_m", "flight_time_s", "apogee_m",
                  "apogee_east_m", "apogee_north_m", "time_to_apogee_s", "tower_clear_speed_mps", "steps")
"""One row per flight (the upper stage's in a two-stage run). status: 0 landed, else why it failed
(STATUS_NAMES: the altitude limit, the time limit, the step budget, a step size underflow); failed:
the parachutes failed to deploy."""
BOOSTER_FIELDS = ("booster_status", "booster_failed", "booster_landing_east_m", "booster_landing_north_m",
                  "booster_flight_time_s", "booster_apogee_m")
"""A two-stage run's booster, beside its upper stage."""
INPUT_FIELDS = tuple(f"xi_{name}" for name in PARAMETERS)
BATCH_SIZE = 4000
"""Default flights per chunk: a chunk is one call of the compiled engine (both cores of a process)."""
MC_TOLERANCE = 1e-5
"""Default rtol = atol of Monte Carlo flights: the demo rocket's nominal flight then lands within 0.05 m
and reaches apogee within 0.1 m of its converged flight (rtol 1e-10), in still air and in the embedded
forecast (tested); at 1e-4 its apogee is 1.5 m off, the drag tables' corners at each tabulated Mach
number being stepped across."""


MAX_FLIGHTS = 10_000_000
"""The most flights a run may ask for: 10 million flights of a few seconds' flying each are days."""


class RunError(ValueError):
    """A run asked for what cannot be flown (its size, seed, scenario or workers)."""


def _whole(value, name, low, high):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not low <= value <= high:
        raise RunError(f"{name} must be a whole number from {low:,} to {high:,}, got {value!r}")
    return int(value)


def fields(spec: MonteCarloSpec) -> tuple[str, ...]:
    """The columns of a run's flights (one row per flight)."""
    return OUTCOME_FIELDS + (BOOSTER_FIELDS if spec.scenario_name == "two_stage" else ()) + INPUT_FIELDS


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
    means: dict = None
    """Parameters' centres other than 1 (scales) and 0 (offsets): rocket_sim.stochastic.uncertainty."""
    starts: np.ndarray = None
    """(n, 14) each flight's own air start (rocket_sim.stochastic.engine.fly_many's rows: a live
    prediction's draws of the estimated state), for a description with launch.initial."""

    def __post_init__(self):
        self.n = _whole(self.n, "n", 1, MAX_FLIGHTS)
        self.seed = _whole(self.seed, "seed", 0, 2**63 - 1)
        if self.scenario is not None and self.scenario not in SCENARIOS:
            raise RunError(f"unknown scenario {self.scenario!r} (known: {', '.join(SCENARIOS)})")

    @property
    def scenario_name(self) -> str:
        return self.scenario or self.config.scenario or ("two_stage" if self.config.stages else "simple")

    def draw(self, index: int) -> FlightDraw:
        draw = draw_flight(self.seed, index, self.sigmas, self.config.rocket.recovery.failure_probability,
                           None if self.winds else self.wind_model, self.wind_noise, self.draws, self.means)
        if self.winds:
            grid, winds = self.winds
            draw.profile_wind = (grid, winds[index])
        if self.scenario_name == "two_stage":
            stages, rng = self.config.stages, stage_rng(self.seed, index)
            draw.stage_failed = tuple(deployment_fails(c.recovery, rng) for c in (stages.upper, stages.booster))
        elif self.scenario_name == "parachute_failure":
            draw.failed = True
        draw.failed = draw.failed and bool(self.config.rocket.recovery.parachutes)
        return draw

    def forecast_atmosphere(self) -> Atmosphere:
        return Atmosphere(self.config.site.altitude, self.forecast)

    def air(self) -> Air:
        """The forecast's air (thermodynamic state and gravity) that every flight shares."""
        return self.forecast_atmosphere().air(gravity_model(self.config.gravity, self.config.site.altitude,
                                                            self.config.site.latitude))

    def wind(self, draw: FlightDraw) -> tuple[np.ndarray, np.ndarray]:
        return stochastic_wind(self.forecast, self.config.site.altitude, self.wind_model, draw)


def rerun(spec: MonteCarloSpec, index: int) -> FlightResult:
    """Fly flight ``index`` of a run alone, with its history: a FlightResult. The same kernel, noise and
    deployment decisions as in the run, so the same outcome."""
    if spec.starts is not None:
        raise ValueError("a run of air starts drawn one per flight is not flown again alone")
    draw = spec.draw(index)
    grid, wind = spec.wind(draw)
    air = spec.air()
    air = type(air)(air.thermo, np.column_stack([grid, wind]), air.site_altitude)
    two_stage = spec.scenario_name == "two_stage"
    failed = dict(zip(("upper", "booster"), draw.stage_failed)) if two_stage else draw.failed
    return fly(spec.config, air, scenario=spec.scenario_name, values=draw.values, failed=failed)


def run_chunk(spec: MonteCarloSpec, indices: Iterable[int], should_stop: Callable[[], bool] | None = None,
              progress: Callable[[int], None] | None = None) -> dict[str, np.ndarray]:
    """Outcomes and sampled inputs of the flights ``indices``: dict of fields(spec) -> (k,) arrays,
    the completed flights only when ``should_stop`` stopped it (then "cancelled" is True)."""
    indices = list(indices)
    draws = [spec.draw(i) for i in indices]
    program, configs, firsts = scenario_program(spec.config, spec.scenario_name)
    flight = Flight.pack(configs, spec.air(), spec.config.tower, rotation=spec.config.frame_rotation())
    winds = [spec.wind(d) for d in draws]
    grid = winds[0][0]
    if any(g.shape != grid.shape or np.any(g != grid) for g, _ in winds):
        raise ValueError("the flights of a chunk must share one wind grid")
    starts = None if spec.starts is None else np.asarray(spec.starts)[indices]
    out, done = run_flights(spec.config, program, list(firsts.values()), flight, draws, grid,
                            np.stack([w for _, w in winds]), should_stop, progress, starts)
    keep = done.astype(bool)
    if not keep.all():
        out, draws, indices = out[keep], [d for d, k in zip(draws, keep) if k], [i for i, k in zip(indices, keep) if k]
    column = {name: k for k, name in enumerate(BODY_FIELDS)}
    result = {"index": np.array(indices, dtype=float)}
    for name in OUTCOME_FIELDS[1:]:
        result[name] = out[:, 0, column[name]] if name in column else None
    if spec.scenario_name == "two_stage":
        result["failed"] = np.array([d.stage_failed[0] for d in draws], dtype=float)
        result["booster_failed"] = np.array([d.stage_failed[1] for d in draws], dtype=float)
        for name in BOOSTER_FIELDS:
            if name != "booster_failed":
                result[name] = out[:, 1, column[name.removeprefix("booster_")]]
    else:
        result["failed"] = np.array([d.failed for d in draws], dtype=float)
    for name in PARAMETERS:
        result[f"xi_{name}"] = np.array([d.values[name] for d in draws])
    result["cancelled"] = not keep.all()
    return result


def _chunks(n, size):
    """Ranges of at most ``size`` flights: a chunk is one call of the engine and one write to the sink."""
    size = max(1, size)
    return [range(a, min(n, a + size)) for a in range(0, n, size)]


SCHEDULER_TIMEOUT_S = 5.0


class SchedulerError(ValueError):
    """The Dask scheduler named cannot be reached."""


class Cancelled(Exception):
    """The run was asked to stop."""


def _results(spec, chunks, workers, scheduler, should_stop=None, progress=None):
    """Chunk outcomes in chunk order, from wherever they were computed: on a Dask cluster, or here
    with ``workers`` threads. Here ``progress(flights done in the chunk)`` is called every fraction of
    a second (rocket_sim.stochastic.engine.SLICE_S), and when ``should_stop()`` returns True the slice
    in flight is finished, the chunk's completed flights are yielded and Cancelled is raised."""
    if scheduler is not None:
        from dask.distributed import Client
        try:
            client = Client(scheduler, timeout=SCHEDULER_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            raise SchedulerError(f"{scheduler}: no Dask scheduler answered within {SCHEDULER_TIMEOUT_S:g} s "
                                 f"({type(exc).__name__})") from None
        with client:
            # A worker is a process of its own: its kernels' cache is this version's, chosen before the
            # tasks import them (numba's default, beside the sources, can hold code compiled before an
            # edit of a callee).
            from rocket_sim import kernel_cache
            client.run(kernel_cache.configure)
            futures = client.map(run_chunk, [spec] * len(chunks), chunks, pure=False)
            for future in futures:
                yield future.result()
        return
    import numba
    threads = numba.get_num_threads()  # the process's setting, given back however the run ends
    numba.set_num_threads(max(1, min(workers, numba.config.NUMBA_NUM_THREADS)))
    try:
        for chunk in chunks:
            out = run_chunk(spec, chunk, should_stop, progress)
            yield out
            if out.get("cancelled") or (should_stop is not None and should_stop()):
                raise Cancelled
    finally:
        numba.set_num_threads(threads)


@dataclass
class MonteCarloResult:
    summary: dict
    sink: object
    """Where the flights went (the sink given to run)."""


def run(spec: MonteCarloSpec, sink: Sink, chunk_size: int = BATCH_SIZE, workers: int = 2, scheduler: str | None = None,
        polygon: ArrayLike | None = None, keep_out: ArrayLike | None = None,
        progress: Callable[[int, int], None] | None = None,
        should_stop: Callable[[], bool] | None = None) -> MonteCarloResult:
    """Fly the run, every flight written through ``sink`` (rocket_sim.stochastic.sinks); returns
    MonteCarloResult.

    ``progress(completed, total)`` is called as flights complete (every fraction of a second): the
    caller draws a bar or sends feedback. ``should_stop()`` is polled as often; when it returns True
    the flights under way are finished and the result holds the flights completed so far, with
    ``summary["cancelled"]`` True."""
    workers = _whole(workers, "workers", 1, 1024)
    acc = LandingAccumulator(polygon, keep_out)
    # Every body that lands has its statistics: a two-stage run's booster beside its upper stage.
    prefixes = ("", "booster_") if spec.scenario_name == "two_stage" else ("",)
    accumulators = {prefix: acc if not prefix else LandingAccumulator(polygon, keep_out) for prefix in prefixes}
    failures = {prefix: {} for prefix in prefixes}
    chunks = _chunks(spec.n, chunk_size)

    def running(in_chunk):
        if progress:
            progress(acc.n + in_chunk, spec.n)
    try:
        columns_of_run = fields(spec)
        sink.begin(columns_of_run)
        cancelled = False
        try:
            for out in _results(spec, chunks, workers, scheduler, should_stop, running):
                for prefix, body in accumulators.items():
                    body.add({key: out[prefix + key] for key in ADDED})
                    status = out[prefix + "status"]
                    for code in status[status != 0]:
                        reason = STATUS_NAMES[int(code)] if np.isfinite(code) else "not flown (its stage failed)"
                        failures[prefix][reason] = failures[prefix].get(reason, 0) + 1
                sink.write({name: out[name] for name in columns_of_run})
                running(0)
        except Cancelled:
            cancelled = True
    except BaseException:
        # A run that did not end leaves nothing that looks like its result.
        sink.abort()
        raise
    sink.commit()
    summary = None
    for prefix, body in accumulators.items():
        fraction = None
        if body.n_landed >= 3:
            mean, cov = body.mean_cov()
            inside = np.zeros(2)
            for points in sink.rows((prefix + "landing_east_m", prefix + "landing_north_m"), status=prefix + "status"):
                d2 = mahalanobis_squared(points, mean, cov)
                inside += [(d2 <= 1.0).sum(), (d2 <= 4.0).sum()]
            fraction = {"1sigma": inside[0] / body.n_landed, "2sigma": inside[1] / body.n_landed}
        stats = body.summary(fraction)
        stats["failure_reasons"] = failures[prefix]
        if summary is None:
            summary = stats
        else:
            summary[prefix.rstrip("_")] = stats
    summary.update(seed=spec.seed, scenario=spec.scenario_name, sigmas=dict(spec.sigmas), means=dict(spec.means or {}),
                   n_requested=spec.n,
                   cancelled=cancelled)
    return MonteCarloResult(summary, sink)


def with_tolerance(config: FlightConfig, tolerance: float) -> FlightConfig:
    return replace(config, integration=replace(config.integration, rtol=tolerance, atol=tolerance))
