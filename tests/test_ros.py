"""ROS 2 nodes over real DDS between processes (shared-memory transport, a domain of its own), and
bags read back with independent readers (rosbags, mcap_ros2)."""
import contextlib
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")
pytest.importorskip("rocket_sim_msgs")

os.environ["FASTDDS_BUILTIN_TRANSPORTS"] = "SHM"
os.environ["ROS_DOMAIN_ID"] = str(10 + os.getpid() % 80)
os.environ["RCUTILS_COLORIZED_OUTPUT"] = "0"

from action_msgs.msg import GoalStatus  # noqa: E402
from geometry_msgs.msg import PoseStamped, TwistStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.action import ActionClient  # noqa: E402
from rocket_sim_msgs.action import RunMonteCarlo  # noqa: E402
from rocket_sim_msgs.msg import FlightEvent  # noqa: E402
from rocket_sim_msgs.srv import SampleWindProfiles  # noqa: E402
from ros_nodes import BIN, node_and_executor, spin_until, start, stop  # noqa: E402
from sensor_msgs.msg import FluidPressure, Imu, NavSatFix  # noqa: E402

from rocket_sim import default_rocket_path, fly, load_rocket  # noqa: E402
from rocket_sim.io.profile import default_forecast_path, load_atmosphere  # noqa: E402

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def ros():
    yield from node_and_executor("rocket_sim_test")


@pytest.mark.slow
def test_flight_sim_publishes_telemetry_that_matches_the_library(ros):
    node, executor = ros
    received = {"pose": [], "twist": [], "odom": [], "imu": [], "pressure": [], "navsat": [], "events": []}
    # Deep enough for a whole flight: a test process slowed by load takes its messages late, not never.
    depth = 20000
    subs = [node.create_subscription(PoseStamped, "/pose", lambda m: received["pose"].append(m), depth),
            node.create_subscription(TwistStamped, "/twist", lambda m: received["twist"].append(m), depth),
            node.create_subscription(Odometry, "/odom", lambda m: received["odom"].append(m), depth),
            node.create_subscription(Imu, "/imu/data", lambda m: received["imu"].append(m), depth),
            node.create_subscription(FluidPressure, "/pressure", lambda m: received["pressure"].append(m), depth),
            node.create_subscription(NavSatFix, "/navsat/fix", lambda m: received["navsat"].append(m), depth),
            node.create_subscription(FlightEvent, "/flight_events", lambda m: received["events"].append(m), 100)]
    weather = start("weather")
    # The node waits for this process to have taken every sample (ack_timeout): on a machine busy with
    # other work this single-threaded subscriber takes the 60,000 messages at under 1,000 a second, so
    # the wait is long enough for that, and the test waits as long.
    sim = start("flight_sim", "real_time_factor:=20.0", "publish_rate:=50.0", "weather_timeout:=5.0",
                "wait_for_subscribers:=1", "ack_timeout:=400.0")
    try:
        assert spin_until(executor, lambda: sim.poll() is not None, 480), "flight_sim did not finish"
        log = sim.stdout.read()
        assert sim.returncode == 0, log
        assert "forecast from the weather node" in log
        published = int(re.search(r"published (\d+) samples", log).group(1))
        spin_until(executor, lambda: all(len(received[k]) == published for k in received if k != "events"), 60)
    finally:
        stop(sim, weather)
        for s in subs:
            node.destroy_subscription(s)
    config = load_rocket(default_rocket_path())
    expected = fly(config, load_atmosphere(default_forecast_path(), config.site)).summary()
    t = np.array([m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in received["pose"]])
    z = np.array([m.pose.position.z for m in received["pose"]])
    # A sample every 20 ms: one second (the default pad_time) at rest before ignition, the flight, and
    # one at the landing; ROS time 0 is the first pad sample.
    assert published == 50 + np.arange(0.0, expected["flight_time_s"], 0.02).size + 1, log
    counts = {k: len(v) for k, v in received.items()}
    assert len(t) == published, f"received {counts} of {published}; flight_sim's log:\n{log}"
    assert t[0] == 0.0 and t[50] == pytest.approx(1.0, abs=1e-9)
    assert np.median(np.diff(t)) == pytest.approx(0.02, rel=1e-6)
    assert np.all(np.diff(t) > 0)
    assert z.max() == pytest.approx(expected["apogee_m"], abs=1.0)
    last = received["pose"][-1].pose.position
    assert (last.x, last.y) == pytest.approx((expected["landing_east_m"], expected["landing_north_m"]), abs=1.0)
    names = [e.name for e in received["events"]]
    assert names[0] == "liftoff" and names[-1] == "landed"
    assert names.index("tower_clear") < names.index("burnout") < names.index("apogee") < names.index("main")
    assert received["events"][names.index("apogee")].position.z == pytest.approx(expected["apogee_m"], abs=0.5)
    # Every stream whole: reliable delivery with a history as long as the flight.
    for key in ("pose", "imu", "twist", "odom", "pressure", "navsat"):
        assert len(received[key]) == published, key
    assert received["odom"][0].child_frame_id == "base_link" and received["twist"][0].header.frame_id == "map"
    assert received["pressure"][0].fluid_pressure == pytest.approx(101325.0, rel=1e-4)
    # On the pad the accelerometer reads +g up the roll axis (REP 145), the model's gravity at the site.
    from rocket_sim.core.constants import gravity
    for m in received["imu"][:50]:
        a = m.linear_acceleration
        assert (a.x, a.y, a.z) == pytest.approx((0.0, 0.0, gravity(config.site.altitude)), abs=1e-9)
    assert received["imu"][50].linear_acceleration.z > 10.0  # ignition
    liftoff = received["events"][0].header.stamp
    assert names[0] == "liftoff" and liftoff.sec + liftoff.nanosec * 1e-9 == pytest.approx(1.0, abs=1e-9)


def test_weather_service_profiles_have_shape_and_reproduce(ros):
    node, executor = ros
    weather = start("weather", "max_profiles:=50")
    client = node.create_client(SampleWindProfiles, "/sample_wind_profiles")
    try:
        assert client.wait_for_service(timeout_sec=15)

        def call(**kw):
            future = client.call_async(SampleWindProfiles.Request(lead_time_h=-1.0, **kw))
            assert spin_until(executor, future.done, 15)
            return future.result()

        a, b = call(count=5, seed=3, first_index=0), call(count=5, seed=3, first_index=0)
        assert a.success and len(a.profiles) == 5
        for p, q in zip(a.profiles, b.profiles):
            assert len(p.altitude) == len(p.east) == len(p.north) == len(p.up) > 10
            assert list(p.east) == list(q.east)
        other = call(count=1, seed=4, first_index=0)
        assert list(other.profiles[0].east) != list(a.profiles[0].east)
        too_many = call(count=51, seed=3, first_index=0)
        assert not too_many.success and "max_profiles = 50" in too_many.message
        assert weather.poll() is None  # still serving
    finally:
        node.destroy_client(client)
        stop(weather)


@contextlib.contextmanager
def montecarlo_graph(node, *params):
    """weather and montecarlo nodes, and an action client of the Monte Carlo server."""
    processes = {"weather": start("weather"), "montecarlo": start("montecarlo", *params)}
    client = ActionClient(node, RunMonteCarlo, "/run_montecarlo")
    try:
        assert client.wait_for_server(timeout_sec=20)
        yield client, processes
    finally:
        client.destroy()
        stop(*processes.values())


def test_montecarlo_action_equals_the_command_line(ros, tmp_path):
    node, executor = ros
    reasons = ("n must be between 1 and max_flights = 100", "sigma of 'c_a' must be finite and not negative")
    with montecarlo_graph(node, "max_flights:=100", "workers:=1") as (client, processes):
        # A goal out of bounds is rejected when it arrives, the reason in the node's log.
        for goal in (RunMonteCarlo.Goal(n=1000, seed=5), RunMonteCarlo.Goal(n=5, seed=5, sigma=["c_a=-1"])):
            assert not send_goal(executor, client, goal).accepted
        feedback = []
        handle = run_goal(executor, client, RunMonteCarlo.Goal(n=12, seed=5), lambda f: feedback.append(f.feedback))
        result_future = handle.get_result_async()
        assert spin_until(executor, result_future.done, 240)
        result = result_future.result().result
        assert result.success, result.message
    assert feedback and feedback[-1].completed == 12 and feedback[-1].total == 12
    log = processes["montecarlo"].stdout.read()
    assert all(f"goal rejected: {reason}" in log for reason in reasons), log
    cli = subprocess.run([sys.executable, "-m", "rocket_sim.cli", "montecarlo", "-n", "12", "--seed", "5",
                          "--forecast", str(default_forecast_path()), "--workers", "1", "--out", str(tmp_path), "--json"],
                         capture_output=True, text=True, timeout=300)
    assert cli.returncode == 0, cli.stderr
    expected = json.loads(cli.stdout)
    stats = result.statistics
    assert stats.n == expected["n"] == 12 and stats.n_failed == expected["n_failed"]
    assert stats.mean_east == pytest.approx(expected["landing_mean_east_m"], abs=1e-3)
    assert stats.mean_north == pytest.approx(expected["landing_mean_north_m"], abs=1e-3)
    assert list(stats.covariance) == pytest.approx(np.ravel(expected["landing_cov"]), abs=1e-2)
    assert stats.ellipse_2sigma.semi_major == pytest.approx(expected["ellipse_2sigma"][0], abs=1e-3)
    assert stats.apogee_mean == pytest.approx(expected["apogee_mean_m"], abs=1e-3)
    assert len(result.landings.poses) == 12


def send_goal(executor, client, goal, feedback=None):
    """The server's answer to a goal (its handle, accepted or not). A request sent while the server has
    not yet matched this client's response reader gets no answer (DDS drops it; seen once in 12 runs
    under two busy cores): ask again, as a client that waits in vain would."""
    for timeout in (20, 40):
        future = client.send_goal_async(goal, feedback_callback=feedback)
        if spin_until(executor, future.done, timeout):
            break
    assert future.done()
    return future.result()


def run_goal(executor, client, goal, feedback=None):
    handle = send_goal(executor, client, goal, feedback)
    assert handle.accepted
    return handle


@pytest.mark.slow
def test_montecarlo_goal_gives_feedback_with_eta_and_cancels_within_a_second(ros):
    node, executor = ros
    feedback = []
    with montecarlo_graph(node, "workers:=2") as (client, _):
        handle = run_goal(executor, client, RunMonteCarlo.Goal(n=20000, seed=3),
                          lambda f: feedback.append((time.monotonic(), f.feedback)))
        assert spin_until(executor, lambda: any(f.completed > 0 for _, f in feedback), 120), "no progress"
        spin_until(executor, lambda: False, 3.0)  # a few periods of feedback to count
        cancel = handle.cancel_goal_async()
        asked = time.monotonic()
        assert spin_until(executor, cancel.done, 10) and cancel.result().goals_canceling
        result = handle.get_result_async()
        assert spin_until(executor, result.done, 30)
        ended = time.monotonic() - asked
        assert result.result().status == GoalStatus.STATUS_CANCELED
        stats = result.result().result.statistics
        done = max(f.completed for _, f in feedback)
        assert 0 < done <= stats.n < 20000 and "canceled after" in result.result().result.message
        assert len(result.result().result.landings.poses) == stats.n - stats.n_failed
        # The node serves the next goal at once: its workers are gone.
        again = run_goal(executor, client, RunMonteCarlo.Goal(n=4, seed=3)).get_result_async()
        assert spin_until(executor, again.done, 120) and again.result().result.success
    assert ended < 1.0, f"the goal ended {ended:.2f} s after the cancel"
    # Feedback on the node's timer (and as each slice of flights ends): by the node's own clock
    # (elapsed_s) at least one a period, and as this process takes it never a stall a user would see (a
    # tick may be late by either process's scheduling on busy cores; a missed one is a gap of two periods).
    from rocket_sim.ros.montecarlo import FEEDBACK_PERIOD_S
    elapsed = [f.elapsed_s for _, f in feedback]
    assert len(elapsed) >= (elapsed[-1] - elapsed[0]) / FEEDBACK_PERIOD_S, np.diff(elapsed)
    assert max(np.diff([t for t, _ in feedback])) < 2 * FEEDBACK_PERIOD_S, np.diff([t for t, _ in feedback])
    last = feedback[-1][1]
    assert last.total == 20000 and last.elapsed_s > 0 and np.isfinite(last.eta_s) and last.eta_s > 0


def test_montecarlo_goal_aborts_when_weather_dies_and_node_stops_on_sigterm_mid_goal(ros):
    node, executor = ros
    with montecarlo_graph(node, "weather_timeout:=2.0", "workers:=2") as (client, processes):
        stop(processes["weather"])
        handle = run_goal(executor, client, RunMonteCarlo.Goal(n=50, seed=1))
        result = handle.get_result_async()
        assert spin_until(executor, result.done, 30), "the goal never ended without weather"
        assert result.result().status == GoalStatus.STATUS_ABORTED
        assert "weather" in result.result().result.message
        processes["weather"] = start("weather")
        # Under load the restarted weather node takes seconds to serve: the goal is sent once it does.
        service = node.create_client(SampleWindProfiles, "/sample_wind_profiles")
        assert service.wait_for_service(timeout_sec=60), "the restarted weather node never served"
        node.destroy_client(service)
        feedback = []
        run_goal(executor, client, RunMonteCarlo.Goal(n=20000, seed=2), lambda f: feedback.append(f.feedback))
        # Feedback comes from the goal's timer from its start (fetching winds, then flying): it is running.
        assert spin_until(executor, lambda: bool(feedback), 120), "the goal never ran"
        mc = processes["montecarlo"]
        mc.send_signal(signal.SIGTERM)
        output, _ = mc.communicate(timeout=15)
        assert mc.returncode == 0 and "Traceback" not in output, output


def read_bag(path):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore
    store = get_typestore(Stores.ROS2_JAZZY)
    out = {}
    with Reader(path) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        for conn, stamp, raw in reader.messages():
            out.setdefault(conn.topic, []).append((stamp, raw, conn.msgtype))
    return types, out, store


def test_offline_bag_reads_back_with_independent_readers(tmp_path):
    bag = tmp_path / "flight"
    run = subprocess.run([sys.executable, "-m", "rocket_sim.cli", "fly", "--bag", str(bag), "--rate", "20", "--json"],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    summary = json.loads(run.stdout)
    types, messages, store = read_bag(bag)
    assert types == {"/clock": "rosgraph_msgs/msg/Clock", "/pose": "geometry_msgs/msg/PoseStamped",
                     "/twist": "geometry_msgs/msg/TwistStamped", "/odom": "nav_msgs/msg/Odometry",
                     "/imu/data": "sensor_msgs/msg/Imu", "/pressure": "sensor_msgs/msg/FluidPressure",
                     "/navsat/fix": "sensor_msgs/msg/NavSatFix", "/flight_events": "rocket_sim_msgs/msg/FlightEvent"}
    n = int(np.floor(summary["flight_time_s"] * 20)) + 1
    for topic in ("/pose", "/imu/data", "/navsat/fix", "/odom"):
        stamps = [s for s, _, _ in messages[topic]]
        assert len(stamps) in (n, n + 1) and np.all(np.diff(stamps) > 0)
    assert len(messages["/flight_events"]) == len(summary["events"])
    z = [store.deserialize_cdr(raw, t).pose.position.z for _, raw, t in messages["/pose"]]
    assert max(z) == pytest.approx(summary["apogee_m"], abs=0.5)
    # mcap_ros2 decodes every message with the schemas in the file.
    from mcap_ros2.reader import read_ros2_messages
    decoded = sum(1 for _ in read_ros2_messages(str(next(bag.glob("*.mcap")))))
    assert decoded == sum(len(v) for v in messages.values())


def wait_for_subscriber(executor, *publishers, timeout=30):
    assert spin_until(executor, lambda: all(p.get_subscription_count() > 0 for p in publishers), timeout), \
        "the recorder never subscribed"


@pytest.mark.slow
def test_recorder_killed_at_random_points_loses_at_most_the_last_second(ros, tmp_path):
    from rclpy.qos import QoSProfile
    from rosbag2_rules import check_bag
    from std_msgs.msg import Float64

    from rocket_sim.io.bag import bag_problem, reindex
    node, executor = ros
    seed = 20261220  # kill points drawn once, the same in every run: a failure can be replayed
    rng = np.random.default_rng(seed)
    for run in range(5):
        kill_after = rng.uniform(1.2, 4.0)
        bag, topic = tmp_path / f"killed{run}", f"/kill_test{run}"
        # A topic per run: a killed recorder stays in the graph until its lease runs out.
        publisher = node.create_publisher(Float64, topic, QoSProfile(depth=1000))
        # Every other run splits the bag each second, so the kill damages one file of several.
        recorder = start("recorder", f"bag:={bag}", f"topics:=[{topic}]", f"max_bag_duration:={1.0 if run % 2 else 0.0}")
        try:
            wait_for_subscriber(executor, publisher)
            # Matched is not yet delivering under load: publish until the recorder's first chunk is on
            # disk, so what is measured is the crash, not discovery. Those messages are not counted.
            k, deadline = 0, time.monotonic() + 60
            while not any(p.stat().st_size > 4096 for p in bag.glob("*.mcap")) and time.monotonic() < deadline:
                publisher.publish(Float64(data=float(-1 - k)))
                k += 1
                time.sleep(0.002)
            published, k, t0 = [], 0, time.monotonic()
            while time.monotonic() - t0 < kill_after:
                publisher.publish(Float64(data=float(k)))
                published.append((time.monotonic(), float(k)))
                k += 1
                time.sleep(0.002)
            killed_at = time.monotonic()
            recorder.send_signal(signal.SIGKILL)
            recorder.wait(timeout=10)
        finally:
            stop(recorder)
            node.destroy_publisher(publisher)
        assert bag_problem(bag) is not None
        reindex(bag)
        messages, store = check_bag(bag)
        kept = {v for _, raw, t in messages.get(topic, []) if (v := store.deserialize_cdr(raw, t).data) >= 0}
        due = {value for wall, value in published if wall < killed_at - 1.0}
        assert due <= kept, (f"seed {seed}, run {run}: killed {kill_after:.2f} s in, lost "
                             f"{len(due - kept)} of {len(due)} messages published more than 1 s before")


SENSOR_SAMPLES = 150


def test_recorder_matches_publishers_qos_and_exits_cleanly_on_sigterm(ros, tmp_path):
    import yaml
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rosbag2_rules import check_bag
    from std_msgs.msg import Float64, String
    node, executor = ros
    sensor = node.create_publisher(Float64, "/qos_sensor", QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT))
    latched = node.create_publisher(String, "/qos_latched", QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    latched.publish(String(data="before the recorder started"))
    bag = tmp_path / "qos"
    recorder = start("recorder", f"bag:={bag}", "topics:=[/qos_sensor, /qos_latched]")
    try:
        # The recorder subscribes to each topic when it discovers it, in no set order: under load the
        # latched topic can come a second after the other one.
        wait_for_subscriber(executor, sensor, latched)
        # Best effort: the recorder takes samples only once it has matched the writer too, which under
        # load can come a second or more after the writer has matched it; 3 s of samples.
        for k in range(SENSOR_SAMPLES):
            sensor.publish(Float64(data=float(k)))
            time.sleep(0.02)
        spin_until(executor, lambda: False, 0.5)
        recorder.send_signal(signal.SIGTERM)
        output, _ = recorder.communicate(timeout=20)
    finally:
        stop(recorder)
        node.destroy_publisher(sensor)
        node.destroy_publisher(latched)
    assert recorder.returncode == 0 and "Traceback" not in output, output
    messages, store = check_bag(bag)
    assert [store.deserialize_cdr(raw, t).data for _, raw, t in messages["/qos_latched"]] == ["before the recorder started"]
    # Best effort promises nothing of the first samples (they may go before the recorder has matched the
    # writer); on one machine it loses none after: the last two thirds, published a second or more
    # after matching, are all there, in order. A reliable-only recorder records none.
    values = [store.deserialize_cdr(raw, t).data for _, raw, t in messages["/qos_sensor"]]
    assert values == sorted(values) and set(values) <= set(map(float, range(SENSOR_SAMPLES)))
    assert set(map(float, range(SENSOR_SAMPLES // 3, SENSOR_SAMPLES))) <= set(values)
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    offered = {t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"][0]
               for t in info["topics_with_message_count"]}
    assert offered["/qos_sensor"]["reliability"] == "best_effort"
    assert offered["/qos_latched"]["durability"] == "transient_local"


BAD_PARAMETERS = [
    ("flight_sim", "publish_rate:=-1.0", "'publish_rate' must be a finite number above 0"),
    ("flight_sim", "publish_rate:=inf", "'publish_rate' must be a finite number"),
    ("flight_sim", "publish_rate:=1e6", "at most 1000"),
    ("flight_sim", "real_time_factor:=nan", "'real_time_factor' must be a finite number"),
    ("flight_sim", "noise_seed:=-1", "'noise_seed' must be an integer of at least 0"),
    ("flight_sim", "accel_bias:=[1.0, 2.0]", "'accel_bias' must be 3 finite numbers"),
    ("flight_sim", "accel_noise:=-0.5", "'accel_noise' must be a finite number at least 0"),
    ("flight_sim", "frame_id:=", "bad command-line arguments"),
    ("flight_sim", "frame_id:=' '", "'frame_id' must not be empty"),
    ("flight_sim", "use_sim_time:=true", "'use_sim_time': flight_sim publishes /clock"),
    ("flight_sim", "scenario:=orbit", "'scenario' must be one of"),
    ("flight_sim", "rocket:=/dev/null/x.yaml", "x.yaml"),
    ("weather", "site_altitude:=nan", "'site_altitude' must be a finite number"),
    ("weather", "max_profiles:=0", "'max_profiles' must be an integer from 1"),
    ("montecarlo", "workers:=0", "'workers' must be an integer from 1"),
    ("montecarlo", "rtol:=0.0", "'rtol' must be a finite number"),
    ("montecarlo", "uncertainty:=/dev/null/u.json", "u.json"),
    ("recorder", "topics:=[]", "'topics' must name at least one topic"),
    ("recorder", "bag:=/proc/rocket_sim/x", "'bag': cannot create bag directory"),
    ("recorder", "max_bag_duration:=-1.0", "'max_bag_duration' must be a finite number at least 0"),
    ("avionics_replay", "rate_factor:=-5.0", "'rate_factor' must be a finite number at least 0"),
]


@pytest.mark.parametrize("executable, parameter, message", BAD_PARAMETERS)
def test_bad_parameter_exits_with_one_line_naming_it(executable, parameter, message):
    extra = ["-p", f"log:={ROOT / 'bags' / 'ndrt_2020_raven'}"] if executable == "avionics_replay" else []
    out = subprocess.run([str(BIN / executable), "--ros-args", "-p", parameter, *extra], capture_output=True,
                         text=True, timeout=60)
    text = out.stdout + out.stderr
    assert out.returncode == 2, text
    assert message in text and "Traceback" not in text, text
    assert f"[{executable}]: cannot start" in text


def test_required_weather_that_never_answers_is_an_error_not_still_air():
    out = subprocess.run([str(BIN / "flight_sim"), "--ros-args", "-p", "require_weather:=true", "-p",
                          "weather_timeout:=0.5", "-p", "real_time_factor:=0.0"], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 2 and "require_weather is set" in out.stdout + out.stderr
    assert "published" not in out.stdout + out.stderr


def test_parameters_of_a_running_flight_sim_are_applied_or_refused_with_a_reason(ros):
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient
    from std_srvs.srv import Trigger
    node, executor = ros
    events = []
    sub = node.create_subscription(FlightEvent, "/flight_events", lambda m: events.append(m.name), 100)
    sim = start("flight_sim", "autostart:=false", "weather_timeout:=0.0", "publish_rate:=10.0")
    client = AsyncParameterClient(node, "flight_sim")
    fly_client = node.create_client(Trigger, "/flight_sim/fly")
    try:
        assert client.wait_for_services(timeout_sec=20)

        def set_one(name, value):
            future = client.set_parameters([Parameter(name, value=value)])
            assert spin_until(executor, future.done, 20)
            return future.result().results[0]

        assert set_one("real_time_factor", 0.0).successful
        future = client.get_parameters(["real_time_factor"])
        assert spin_until(executor, future.done, 20) and future.result().values[0].double_value == 0.0
        for name, value, reason in (("real_time_factor", float("nan"), "must be a finite number"),
                                    ("publish_rate", 50.0, "read-only"), ("rocket", "x.yaml", "read-only"),
                                    ("use_sim_time", True, "publishes /clock itself"),
                                    ("scenario", "orbit", "must be one of")):
            refused = set_one(name, value)
            assert not refused.successful and reason in refused.reason, (name, refused.reason)
        # Applied at the next flight: as fast as possible, it lands in seconds (at the start's real
        # time it would take three minutes).
        assert fly_client.wait_for_service(timeout_sec=20)
        future = fly_client.call_async(Trigger.Request())
        assert spin_until(executor, future.done, 20) and future.result().success
        assert spin_until(executor, lambda: "landed" in events, 60), events
    finally:
        node.destroy_client(fly_client)
        node.destroy_subscription(sub)
        stop(sim)


@pytest.mark.slow
def test_avionics_replay_publishes_a_real_log(ros):
    node, executor = ros
    received = []
    # A queue that holds the whole log: a subscriber slowed by a busy machine then loses nothing.
    sub = node.create_subscription(Imu, "/imu/data", lambda m: received.append(m), 10_000)
    log_path = ROOT / "rocket_sim" / "data" / "flights" / "ndrt_2020" / "raven_flight_data.csv"
    # As for flight_sim's telemetry: the replay stays until this subscriber has every sample.
    replay = start("avionics_replay", f"log:={log_path}", "rate_factor:=5.0", "wait_for_subscribers:=1",
                   "ack_timeout:=400.0")
    try:
        assert spin_until(executor, lambda: replay.poll() is not None, 480), "avionics_replay did not finish"
        spin_until(executor, lambda: False, 1.0)
        assert replay.returncode == 0, replay.stdout.read()
    finally:
        stop(replay)
        node.destroy_subscription(sub)
    from rocket_sim.io.logs import load_log
    log = load_log(log_path)
    assert len(received) == log.accel_time.size
    peak = max(m.linear_acceleration.z for m in received)
    assert peak == pytest.approx(np.max(log.specific_force[:, 2]))


def test_shipped_bags_read_back():
    from rocket_sim.ros.log_bag import bag_to_log
    log = bag_to_log(ROOT / "bags" / "ndrt_2020_raven")
    assert log.apogee()[1] == pytest.approx(1320.357, abs=0.01)
    hedy = bag_to_log(ROOT / "bags" / "hedy_2025_cats")
    assert hedy.specific_force.shape[1] == 3 and np.all(np.isfinite(hedy.specific_force))


def test_flight_sim_flies_on_request(ros):
    from std_srvs.srv import Trigger
    node, executor = ros
    events = []
    sub = node.create_subscription(FlightEvent, "/flight_events", lambda m: events.append(m.name), 100)
    sim = start("flight_sim", "autostart:=false", "real_time_factor:=0.0", "publish_rate:=10.0",
                "weather_timeout:=0.0")
    client = node.create_client(Trigger, "/flight_sim/fly")
    try:
        assert client.wait_for_service(timeout_sec=20)
        future = client.call_async(Trigger.Request())
        assert spin_until(executor, future.done, 20) and future.result().success
        assert spin_until(executor, lambda: "landed" in events, 60)
        assert sim.poll() is None  # without autostart it stays up for the next request
    finally:
        node.destroy_client(client)
        node.destroy_subscription(sub)
        stop(sim)
    assert events[-1] == "landed" and "apogee" in events


@pytest.mark.slow
def test_launch_file_runs_the_graph_and_leaves_a_complete_bag(tmp_path):
    from rosbag2_rules import check_bag
    bag = tmp_path / "launched"
    out = subprocess.run([sys.executable, "-m", "rocket_sim.cli", "launch", str(ROOT / "launch_configs" / "sim.launch.yaml"),
                          f"bag:={bag}", "real_time_factor:=20.0", "publish_rate:=20.0"], capture_output=True, text=True,
                         timeout=180)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    assert f"[launch] bag: {bag.resolve()}" in out.stdout
    # The recorder subscribed before flight_sim published (no timeout, nothing missed from t = 0), and
    # the graph that starts weather flies in its forecast, every time.
    assert "fewer than" not in out.stdout + out.stderr
    assert "forecast from the weather node" in out.stdout + out.stderr
    messages, store = check_bag(bag)
    names = [store.deserialize_cdr(raw, t).name for _, raw, t in messages["/flight_events"]]
    result = fly(load_rocket(default_rocket_path()))
    assert names == [e.name for e in sorted(result.bodies[result.main].events, key=lambda e: e.t)]
    assert len(names) == 8
    published = int(re.search(r"published (\d+) samples", out.stdout + out.stderr).group(1))
    for topic in ("/clock", "/pose", "/twist", "/odom", "/imu/data", "/pressure", "/navsat/fix"):
        assert len(messages[topic]) == published, topic
    first = store.deserialize_cdr(messages["/pose"][0][1], "geometry_msgs/msg/PoseStamped").header.stamp
    assert (first.sec, first.nanosec) == (0, 0)
    assert "/forecast" in messages
    z = [store.deserialize_cdr(raw, t).pose.position.z for _, raw, t in messages["/pose"]]
    assert max(z) > 3000


def test_launch_refuses_an_unknown_argument(tmp_path):
    out = subprocess.run([sys.executable, "-m", "rocket_sim.cli", "launch", str(ROOT / "launch_configs" / "sim.launch.yaml"),
                          "colour:=red"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "colour: no such launch argument" in out.stderr


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return Path(f"/proc/{pid}").exists() and "Z" not in Path(f"/proc/{pid}/stat").read_text().split()[2]


def _launch(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "rocket_sim.cli", "launch", *map(str, args)], capture_output=True,
                          text=True, timeout=timeout)


@pytest.mark.parametrize("text, message", [
    ("launch:\n- arg: {default: x}\n", "launch[0].arg: needs a 'name'"),
    ("launch:\n- node: {pkg: rocket_sim, exec: weather, param: [{name: a}]}\n", "needs 'name' and 'value', or 'from'"),
    ("launch:\n- node: {pkg: rocket_sim}\n", "launch[0].node: needs 'exec'"),
    ("launch:\n- node: {pkg: rocket_sim, exec: weather, remap: [{from: a}]}\n", "needs 'from' and 'to'"),
    ("launch:\n- node: [1, 2]\n", "expected a mapping"),
])
def test_launch_refuses_malformed_files_in_one_line(tmp_path, text, message):
    path = tmp_path / "bad.launch.yaml"
    path.write_text(text)
    out = _launch(path)
    assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr, out.stderr


def test_launch_with_a_missing_executable_fails_and_leaves_no_node_running(tmp_path):
    path = tmp_path / "missing.launch.yaml"
    path.write_text("launch:\n- node: {pkg: rocket_sim, exec: weather, name: weather}\n"
                    "- node: {pkg: rocket_sim, exec: no_such_node, name: ghost}\n")
    out = _launch(path)
    assert out.returncode == 2 and "ghost: cannot start 'no_such_node'" in out.stderr, out.stderr
    pid = int(re.search(r"started weather \(pid (\d+)\)", out.stdout).group(1))
    assert not _alive(pid)


@pytest.mark.slow
def test_launch_fails_when_the_recorder_cannot_start_and_stops_the_flight(tmp_path):
    (tmp_path / "bag").mkdir()
    (tmp_path / "bag" / "old").write_text("an earlier recording")
    out = _launch(ROOT / "launch_configs" / "sim.launch.yaml", f"bag:={tmp_path / 'bag'}", "real_time_factor:=1.0")
    assert out.returncode == 2, out.stdout + out.stderr
    assert "recorder failed (2)" in out.stdout and "[launch] bag:" not in out.stdout
    assert "exists and is not empty" in out.stderr
    for pid in map(int, re.findall(r"\(pid (\d+)\)", out.stdout)):
        assert not _alive(pid)


def test_nodes_die_with_a_killed_launcher(tmp_path):
    launcher = subprocess.Popen([sys.executable, "-m", "rocket_sim.cli", "launch", str(ROOT / "launch_configs" /
                                 "sim.launch.yaml"), f"bag:={tmp_path / 'bag'}"], stdout=subprocess.PIPE, text=True)
    pids = []
    try:
        while len(pids) < 3:
            line = launcher.stdout.readline()
            assert line, "the launcher ended before starting its nodes"
            pids += [int(p) for p in re.findall(r"\(pid (\d+)\)", line)]
        launcher.send_signal(signal.SIGKILL)
        launcher.wait(timeout=10)
        deadline = time.monotonic() + 30
        while any(map(_alive, pids)) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(map(_alive, pids))
    finally:
        for pid in pids:
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
