"""What the DDS tests share: the nodes started as processes (the executables of .venv/bin), stopped
or interrupted with their output, a test node and its executor, spinning until a condition holds."""
import signal
import subprocess
import sys
import time
from pathlib import Path

BIN = Path(sys.executable).parent


def start(name, *params):
    argv = [str(BIN / name), "--ros-args"]
    for p in params:
        argv += ["-p", p]
    return subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def stop(*procs):
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    for p in procs:
        try:
            p.wait(timeout=15)
        except subprocess.TimeoutExpired:
            p.kill()


def interrupt(*procs):
    """SIGINT to each of ``procs`` still running (None: not started), then their outputs ("" for None)."""
    for p in procs:
        if p is not None and p.poll() is None:
            p.send_signal(signal.SIGINT)
    return [p.communicate(timeout=30)[0] if p is not None else "" for p in procs]


def node_and_executor(name):
    """A generator for a module fixture: (node, executor) of a fresh rclpy context."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    rclpy.init()
    node = rclpy.create_node(name)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    yield node, executor
    node.destroy_node()
    rclpy.shutdown()


def spin_until(executor, done, timeout):
    deadline = time.monotonic() + timeout
    while not done() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    return done()
