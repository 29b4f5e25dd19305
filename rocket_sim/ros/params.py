"""Shared by the nodes: parameters declared with descriptions, and a main() that reports bad input as
one clear log line and a non-zero exit instead of a traceback."""
import sys
import threading

import rclpy
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor

from rocket_sim.flight.blocks import FlightError
from rocket_sim.flight.scenarios import ScenarioError
from rocket_sim.io.errors import InputError
from rocket_sim.stochastic.sampling import SigmaError

BAD_INPUT = (InputError, ScenarioError, FlightError, SigmaError, ValueError)


class NodeParameterError(ValueError):
    """A parameter value the node cannot work with."""


def declare(node, spec):
    """Declare ``spec`` {name: (default, description)} on ``node``; returns {name: value}."""
    values = {}
    for name, (default, description) in spec.items():
        # A whole number given for a real-valued parameter (real_time_factor:=10) is accepted.
        floating = isinstance(default, float)
        try:
            node.declare_parameter(name, default, ParameterDescriptor(description=description, dynamic_typing=floating))
        except (InvalidParameterTypeException, InvalidParameterValueException) as exc:
            raise NodeParameterError(f"parameter '{name}': {exc}") from None
        value = node.get_parameter(name).value
        if floating:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise NodeParameterError(f"parameter '{name}' must be a number, got {value!r}")
            value = float(value)
        values[name] = value
    return values


def start_node(node_class):
    """The node, or None (logged as one line, rclpy shut down) if its parameters or input are bad."""
    try:
        return node_class()
    except BAD_INPUT as exc:
        rclpy.logging.get_logger(node_class.__name__).error(f"cannot start: {exc}")
        rclpy.try_shutdown()
        return None


def run_node(node_class, work=None, args=None):
    """Create the node, spin it, and run ``work(node)`` (if given) beside the executor; ``work``
    returning True shuts the node down. Exit status 0, or 2 on bad parameters or input."""
    rclpy.init(args=sys.argv if args is None else args)
    node = start_node(node_class)
    if node is None:
        return 2
    executor = MultiThreadedExecutor(num_threads=4)
    executor.add_node(node)
    status = [0]

    def run_work():
        try:
            if work(node):
                executor.shutdown(timeout_sec=0)
        except BAD_INPUT as exc:
            node.get_logger().error(f"{exc}")
            status[0] = 2
            executor.shutdown(timeout_sec=0)

    if work is not None:
        threading.Thread(target=run_work, daemon=True).start()
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return status[0]
