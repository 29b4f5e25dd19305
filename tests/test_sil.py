"""Flight software in the loop: the example flight computer (rocket_sim.ros.avionics_example) flying
the demo rocket from the simulated sensors, first without ROS (the stepper, the sensor models and the
computer's decisions), then over DDS with flight_sim in lockstep: the same bag on a busy machine and
an idle one, and a flight computer that does not answer or sends garbage."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

from rocket_sim.core.atmosphere import Atmosphere
from rocket_sim.flight.stepper import Stepper
from rocket_sim.io.config import default_rocket_path, load_rocket
from rocket_sim.stochastic.sensors import SensorModel, SensorSuite

ROOT = Path(__file__).resolve().parent.parent
BRAKED = ROOT / "rocket_sim" / "data" / "rockets" / "paper_l730_air_brakes.yaml"
PERIOD, PAD = 0.01, 1.0


def in_the_loop(config, computer, seed=0):
    """A flight at a 100 Hz tick: each tick's readings to the computer (the accelerometer first, as
    the node hands them), its commands to the flight, as flight_sim's loop does; the flight's events."""
    stepper, sensors = Stepper(config, Atmosphere(config.site.altitude), external_recovery=True), SensorModel(
        SensorSuite(), seed)
    k = 0
    while not stepper.landed:
        t = k * PERIOD
        sample = stepper.sample()
        sample.t = t
        readings = sensors.read(sample)
        for r in readings:
            if r.kind == "imu":
                computer.accel(t, r.value[0][2])
        for r in readings:
            if r.kind == "pressure":
                computer.baro(t, r.value)
        for kind, _, value in computer.commands:
            assert (stepper.deploy(value) if kind == "deploy" else stepper.air_brakes(value)) is None
        computer.commands.clear()
        k += 1
        if t >= PAD:
            stepper.advance(t + PERIOD - PAD)
    return {e.name: e for e in stepper.events}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_example_deploys_at_the_apogee_and_the_main_at_its_altitude(seed):
    pytest.importorskip("rclpy")
    from rocket_sim.ros.avionics_example import FlightComputer
    config = load_rocket(default_rocket_path())
    main = config.rocket.recovery.parachutes[1].deploy_altitude
    events = in_the_loop(config, FlightComputer(main), seed)
    assert abs(events["drogue"].t - events["apogee"].t) < 0.5
    assert events["drogue"].t >= events["apogee"].t  # never while still climbing
    assert abs(events["main"].position[2] - main) < 10.0


@pytest.mark.parametrize("target", [3300.0, 3500.0, 3700.0])
def test_the_example_flies_its_air_brakes_to_a_target_apogee(target):
    pytest.importorskip("rclpy")
    from rocket_sim.ros.avionics_example import FlightComputer
    config = load_rocket(BRAKED)
    events = in_the_loop(config, FlightComputer(300.0, target))
    assert events["apogee"].position[2] == pytest.approx(target, rel=0.01)
    assert abs(events["drogue"].t - events["apogee"].t) < 0.5


def _env():
    return {**os.environ, "FASTDDS_BUILTIN_TRANSPORTS": "SHM", "ROS_DOMAIN_ID": str(10 + (os.getpid() + 7) % 80),
            "RCUTILS_COLORIZED_OUTPUT": "0"}


def _bin(name):
    return str(Path(sys.executable).parent / name)


def lockstep_flight(bag, *params, computer=("-p", "target_apogee:=3500.0")):
    """flight_sim in lockstep with the example computer (None: none) on the braked rocket; (status, log)."""
    env = _env()
    fc = None if computer is None else subprocess.Popen([_bin("avionics_example"), "--ros-args", *computer], env=env,
                                                        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        sim = subprocess.run([_bin("flight_sim"), "--ros-args", "-p", "lockstep:=true", "-p", "external_recovery:=true",
                              "-p", f"rocket:={BRAKED}", "-p", f"bag:={bag}", "-p", "weather_timeout:=0.0",
                              "-p", "control_rate:=50.0", *params], env=env, capture_output=True, text=True, timeout=600)
    finally:
        if fc is not None:
            fc.send_signal(2)
            fc.communicate(timeout=30)
    return sim.returncode, sim.stdout + sim.stderr


def bag_messages(bag):
    """{topic: [(log time ns, message)]}, decoded (CDR's alignment padding is whatever was in memory)."""
    import importlib

    from rclpy.serialization import deserialize_message
    from rosbags.rosbag2 import Reader
    out = {}
    with Reader(bag) as reader:
        for conn, stamp, raw in reader.messages():
            package, _, kind = conn.msgtype.split("/")
            out.setdefault(conn.topic, []).append(
                (stamp, deserialize_message(bytes(raw), getattr(importlib.import_module(f"{package}.msg"), kind))))
    return out


@pytest.mark.ros
@pytest.mark.slow
def test_lockstep_flies_the_same_bag_on_a_busy_machine(tmp_path):
    pytest.importorskip("rocket_sim_msgs")
    status, log = lockstep_flight(tmp_path / "idle")
    assert status == 0, log[-2000:]
    busy = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    try:
        status, log_busy = lockstep_flight(tmp_path / "busy")
    finally:
        for p in busy:
            p.kill()
    assert status == 0, log_busy[-2000:]
    idle, loaded = bag_messages(tmp_path / "idle"), bag_messages(tmp_path / "busy")
    assert set(idle) == set(loaded) and {"/recovery/deploy", "/air_brakes/command", "/sil/tick"} <= set(idle)
    for topic in idle:
        assert idle[topic] == loaded[topic], topic  # every message equal, at its simulation time
    events = {m.name: m for _, m in idle["/flight_events"]}
    assert events["apogee"].position.z == pytest.approx(3500.0, rel=0.01) and "landed" in events


@pytest.mark.ros
def test_no_flight_computer_is_one_line_and_status_2(tmp_path):
    pytest.importorskip("rocket_sim_msgs")
    status, log = lockstep_flight(tmp_path / "none", "-p", "lockstep_timeout:=1.0", computer=None)
    assert status == 2 and "no flight computer subscribes to /sil/tick" in log and "Traceback" not in log


@pytest.mark.ros
def test_garbage_commands_are_refused_and_a_computer_gone_silent_stops_the_flight(tmp_path):
    """A flight computer that sends three commands that cannot be flown (an unknown parachute, the
    main on the pad, a fraction not a number), then stops answering at tick 100."""
    pytest.importorskip("rocket_sim_msgs")
    import math

    from rocket_sim_msgs.msg import AirBrakesCommand, DeployCommand, LoopAck, LoopTick
    from ros_nodes import node_and_executor, spin_until
    from std_msgs.msg import Header

    from rocket_sim.ros.sil import LOOP_QOS
    os.environ.update(_env())
    fixture = node_and_executor("silent_computer")
    node, executor = next(fixture)
    sent, answered = [0], []
    deploy = node.create_publisher(DeployCommand, "/recovery/deploy", LOOP_QOS)
    brakes = node.create_publisher(AirBrakesCommand, "/air_brakes/command", LOOP_QOS)
    ack = node.create_publisher(LoopAck, "/sil/ack", LOOP_QOS)

    def on_tick(tick):
        if tick.step >= 100:
            return
        if tick.step == 10:
            deploy.publish(DeployCommand(header=Header(stamp=tick.header.stamp), device="reserve"))
            deploy.publish(DeployCommand(header=Header(stamp=tick.header.stamp), device="main"))
            brakes.publish(AirBrakesCommand(header=Header(stamp=tick.header.stamp), fraction=math.nan))
            sent[0] += 3
        ack.publish(LoopAck(header=tick.header, step=tick.step, commands=sent[0]))
        answered.append(tick.step)
    node.create_subscription(LoopTick, "/sil/tick", on_tick, LOOP_QOS)
    bag = tmp_path / "silent"
    sim = subprocess.Popen([_bin("flight_sim"), "--ros-args", "-p", "lockstep:=true", "-p", "external_recovery:=true",
                            "-p", f"rocket:={BRAKED}", "-p", f"bag:={bag}", "-p", "weather_timeout:=0.0",
                            "-p", "lockstep_timeout:=2.0"], env=os.environ.copy(), stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
    try:
        assert spin_until(executor, lambda: sim.poll() is not None, 120), "flight_sim did not stop"
    finally:
        if sim.poll() is None:
            sim.kill()
        log = sim.communicate(timeout=30)[0]
        next(fixture, None)
    assert sim.returncode == 2 and "Traceback" not in log, log[-2000:]
    assert "did not answer tick 100 (t = 1.000 s)" in log
    assert "no parachute 'reserve'" in log and "'main' at 0.100 s refused: before liftoff" in log
    assert "the deployment fraction must be a number, got nan" in log
    messages = bag_messages(bag)  # complete, and readable, up to the stop
    assert [m.step for _, m in messages["/sil/tick"]] == list(range(101))
    refused = sorted(m.name for _, m in messages["/flight_events"] if m.name.endswith("_refused"))
    assert refused == ["air_brakes_refused", "main_refused", "reserve_refused"]
    assert answered == list(range(100))


@pytest.mark.ros
@pytest.mark.slow
def test_the_readmes_launch_file_flies_the_loop_to_its_bag(tmp_path):
    pytest.importorskip("rocket_sim_msgs")
    out = subprocess.run([sys.executable, "-m", "rocket_sim.cli", "launch", str(ROOT / "launch_configs" / "sil.launch.yaml"),
                          f"rocket:={BRAKED}", "target_apogee:=3500.0", f"bag:={tmp_path / 'sil'}"], env=_env(),
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    events = {m.name: m for _, m in bag_messages(tmp_path / "sil")["/flight_events"]}
    assert events["apogee"].position.z == pytest.approx(3500.0, rel=0.01)
    assert {"drogue", "main", "landed"} <= set(events) and "main_trigger" not in events


@pytest.mark.ros
def test_a_missing_sensors_file_is_one_line_and_status_2():
    pytest.importorskip("rocket_sim_msgs")
    out = subprocess.run([_bin("flight_sim"), "--ros-args", "-p", "lockstep:=true", "-p", "sensors:=/nonexistent.yaml"],
                         env=_env(), capture_output=True, text=True, timeout=120)
    said = out.stdout + out.stderr
    assert out.returncode == 2 and "/nonexistent.yaml" in said and "Traceback" not in said, said[-2000:]
