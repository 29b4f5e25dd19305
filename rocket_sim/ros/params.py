"""Shared by the nodes: parameters declared with descriptions, and a main() that reports bad input as
one clear log line and a non-zero exit instead of a traceback."""
from __future__ import annotations

import math
import signal
import sys
import threading
from collections.abc import Callable, Iterable, Mapping

import rclpy
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import Executor, ExternalShutdownException, MultiThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from rocket_sim.flight.blocks import FlightError
from rocket_sim.flight.scenarios import SCENARIOS, ScenarioError
from rocket_sim.io.errors import InputError, route_input_warnings
from rocket_sim.stochastic.sampling import SigmaError

RCLError = rclpy_implementation.RCLError
SHUTDOWN_GRACE_S = 10.0
BAD_INPUT = (InputError, ScenarioError, FlightError, SigmaError, ValueError)


class NodeParameterError(ValueError):
    """A parameter value the node cannot work with."""


def number(low: float = -math.inf, high: float = math.inf, above: bool = False) -> Callable[[object], str | None]:
    """Check: a finite number in [low, high] (``above``: strictly above ``low``)."""
    def check(value):
        if not math.isfinite(value) or value < low or value > high or (above and value == low):
            side = "above" if above else "at least"
            return f"must be a finite number {side} {low:g}" + (f" and at most {high:g}" if high < math.inf else "") + \
                f", got {value!r}"
        return None
    return check


def integer(low: int = 0, high: int | None = None) -> Callable[[object], str | None]:
    def check(value):
        if low <= value and (high is None or value <= high):
            return None
        return f"must be an integer from {low} to {high}, got {value}" if high is not None else \
            f"must be an integer of at least {low}, got {value}"
    return check


def nonempty(value: str) -> str | None:
    return None if value.strip() else "must not be empty"


def vector(n: int) -> Callable[[object], str | None]:
    def check(value):
        if len(value) != n or not all(math.isfinite(v) for v in value):
            return f"must be {n} finite numbers, got {list(value)}"
        return None
    return check


def scenario(value: str) -> str | None:
    return None if not value or value in SCENARIOS else f"must be one of {', '.join(SCENARIOS)}"


SHARED = {
    "rocket": ("", "rocket description YAML; empty: the embedded demonstration rocket"),
    "frame_id": ("map", "ENU world frame at the launch pad (REP 105)", nonempty),
}
"""The parameters the flight_sim and montecarlo nodes both declare, declared alike."""


def shared_scenario(doc: str) -> tuple:
    """The ``scenario`` parameter (empty or one of the scenarios), with what empty means for the node."""
    return ("", doc, scenario)


def _coerce(pname, default, value):
    """``value`` as the type of ``default`` (a whole number for a real-valued parameter is accepted)."""
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise NodeParameterError(f"parameter '{pname}' must be a number, got {value!r}")
        return float(value)
    if isinstance(default, list) and default and isinstance(default[0], float):
        if isinstance(value, (list, tuple)) and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                    for v in value):
            return [float(v) for v in value]
        raise NodeParameterError(f"parameter '{pname}' must be a list of numbers, got {value!r}")
    if isinstance(default, list):
        return list(value) if isinstance(value, (list, tuple)) else value
    if not isinstance(value, type(default)) or (isinstance(value, bool) and not isinstance(default, bool)):
        raise NodeParameterError(f"parameter '{pname}' must be of type {type(default).__name__}, got {value!r}")
    return value


def declare(node: Node, spec: Mapping[str, tuple], dynamic: Iterable[str] = (),
            refuse: Mapping[str, str] | None = None) -> dict[str, object]:
    """Declare ``spec`` {name: (default, description[, check])} on ``node``; returns {name: value}.

    ``check(value)`` returns what is wrong with a value, or None. Parameters named in ``dynamic`` may be
    set on the running node: the value is checked and, if good, the returned dict holds it from then
    on (the node applies it when it next uses it); every other parameter is read-only. ``refuse``
    {name: reason} refuses changes to parameters rclpy declares itself (use_sim_time).
    """
    values, checks = {}, {}
    for pname, (default, description, *check) in spec.items():
        descriptor = ParameterDescriptor(description=description, read_only=pname not in dynamic,
                                         dynamic_typing=isinstance(default, (float, list)))
        try:
            node.declare_parameter(pname, default, descriptor)
        except (InvalidParameterTypeException, InvalidParameterValueException) as exc:
            raise NodeParameterError(f"parameter '{pname}': {exc}") from None
        value = _coerce(pname, default, node.get_parameter(pname).value)
        checks[pname] = (default, check[0] if check else None)
        problem = check[0](value) if check else None
        if problem:
            raise NodeParameterError(f"parameter '{pname}' {problem}")
        values[pname] = value

    def on_set(parameters):
        changed = {}
        for parameter in parameters:
            if parameter.name in (refuse or {}):
                return SetParametersResult(successful=False, reason=f"{parameter.name}: {refuse[parameter.name]}")
            if parameter.name not in checks:
                continue
            default, check = checks[parameter.name]
            try:
                value = _coerce(parameter.name, default, parameter.value)
            except NodeParameterError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            problem = check(value) if check else None
            if problem:
                return SetParametersResult(successful=False, reason=f"parameter '{parameter.name}' {problem}")
            changed[parameter.name] = value
        values.update(changed)
        return SetParametersResult(successful=True, reason="applied at the next flight" if changed else "")

    node.add_on_set_parameters_callback(on_set)
    return values


def init(node_class: type, args: list[str] | None = None, **options) -> bool:
    """rclpy.init with the process's arguments; False (one line on stderr) if rclpy refuses them, as it
    does a malformed ``-p name:=value``."""
    try:
        rclpy.init(args=sys.argv if args is None else args, **options)
    except RCLError as exc:
        print(f"[ERROR] [{node_class.NAME}]: cannot start: bad command-line arguments "
              f"({str(exc).splitlines()[0]})", file=sys.stderr)
        return False
    return True


def start_node(node_class: type[Node]) -> Node | None:
    """The node, or None (logged as one line, rclpy shut down) if its parameters or input are bad."""
    route_input_warnings(rclpy.logging.get_logger(node_class.NAME).warn)
    try:
        return node_class()
    except BAD_INPUT as exc:
        rclpy.logging.get_logger(node_class.NAME).error(f"cannot start: {exc}")
        rclpy.try_shutdown()
        return None


def start(node_class: type[Node], args: list[str] | None = None) -> tuple[Node | None, threading.Event | None]:
    """(node, stop event), or (None, None) after one logged line if rclpy or the node refuses the
    arguments. SIGINT and SIGTERM set the event instead of rclpy shutting the context down, so the
    caller decides what must finish before the node goes."""
    if not init(node_class, args, signal_handler_options=SignalHandlerOptions.NO):
        return None, None
    node = start_node(node_class)
    if node is None:
        return None, None
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    return node, stop


def fast_executor() -> Executor:
    """The events executor where rclpy has it: it takes messages about five times faster than the
    single-threaded one, which decides whether a 50x flight is recorded as it is published, and whether
    a predictor keeps up with 10x telemetry beside its predictions (the multi-threaded one's dispatch
    took 30 s of a 34 s replay there, and its queues dropped two samples in three)."""
    try:
        from rclpy.experimental.events_executor import EventsExecutor
        return EventsExecutor()
    except ImportError:
        from rclpy.executors import SingleThreadedExecutor
        return SingleThreadedExecutor()


def run_node(node_class: type[Node], work: Callable[[Node], bool] | None = None, args: list[str] | None = None,
             executor: Callable[[Node], Executor] = lambda node: MultiThreadedExecutor(num_threads=4)) -> int:
    """Create the node, spin it with ``executor(node)`` (callbacks that block each other need threads; a
    node whose callbacks are short and hand long work to its own threads is faster on fast_executor),
    and run ``work(node)`` (if given) beside it; ``work`` returning True shuts the node down. Exit
    status 0, or 2 on bad parameters or input.

    SIGINT and SIGTERM are handled here rather than by rclpy, whose handler shuts the context down
    under running work: the node's ``stopping`` event (if it has one) is set, its ``wait_idle(timeout)``
    lets running work end, and only then are the node and the context shut down."""
    node, done = start(node_class, args)
    if node is None:
        return 2
    spinner = executor(node)
    spinner.add_node(node)
    status = [0]

    def run_work():
        try:
            if work(node):
                done.set()
        except BAD_INPUT as exc:
            node.get_logger().error(f"{exc}")
            status[0] = 2
            done.set()

    if work is not None:
        threading.Thread(target=run_work, daemon=True).start()
    try:
        while not done.is_set():
            spinner.spin_once(timeout_sec=0.1)
    except ExternalShutdownException:
        pass
    finally:
        if hasattr(node, "stopping"):
            node.stopping.set()
        getattr(node, "wait_idle", lambda timeout: None)(SHUTDOWN_GRACE_S)
        spinner.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return status[0]
