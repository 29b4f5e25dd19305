"""A Jazzy user's install: the workspace built with colcon (non-editable, into a scratch directory),
then the real ros2 command line (upstream jazzy sources from ../shared/tools/ros2_jazzy_cli) over it:
ros2 pkg executables, ros2 run, ros2 topic echo, ros2 launch, ros2 interface show, ros2 action
send_goal, and the installed rocket-sim. Without ../shared (a user's machine) the ros2 CLI part is
skipped, saying why; in CI it runs."""
import json
import os
import re
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

pytest.importorskip("rclpy")
pytest.importorskip("rocket_sim_msgs")

pytestmark = [pytest.mark.ros, pytest.mark.slow]

ROOT = Path(__file__).resolve().parent.parent
VENV = Path(sys.prefix)
CLI = ROOT.parent / "shared" / "tools" / "ros2_jazzy_cli" / "install.sh"
NODES = {"flight_sim", "weather", "montecarlo", "recorder", "avionics_replay", "landing_predictor", "ground_station",
         "avionics_example"}


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    """install/ of a colcon build of both packages, as a Jazzy user builds them."""
    colcon = VENV / "bin" / "colcon"
    if not colcon.exists():
        pytest.skip("colcon is not installed in this environment")
    base = tmp_path_factory.mktemp("ws")
    env = dict(os.environ, AMENT_PREFIX_PATH=str(VENV), CMAKE_PREFIX_PATH=str(VENV))
    out = subprocess.run([str(colcon), "--log-base", str(base / "log"), "build", "--base-paths", str(ROOT),
                          str(ROOT / "msg_defs"), "--build-base", str(base / "build"), "--install-base",
                          str(base / "install"), "--cmake-args", f"-DPython3_EXECUTABLE={sys.executable}",
                          "-DBUILD_TESTING=OFF"], capture_output=True, text=True, cwd=base, env=env, timeout=900)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    # colcon built the interfaces first: rocket_sim depends on them.
    order = re.findall(r"Starting >>> (\S+)", out.stdout)
    assert order.index("rocket_sim_msgs") < order.index("rocket_sim"), order
    return base / "install"


def test_installed_build_holds_every_shipped_file_and_runs_without_the_source_tree(workspace, tmp_path):
    site = next((workspace / "rocket_sim" / "lib").glob("python3*/site-packages/rocket_sim"))
    shipped = {p.relative_to(ROOT / "rocket_sim") for p in (ROOT / "rocket_sim" / "data").rglob("*") if p.is_file()}
    installed = {p.relative_to(site) for p in (site / "data").rglob("*") if p.is_file()}
    assert shipped <= installed, f"not installed: {sorted(map(str, shipped - installed))}"
    share = workspace / "rocket_sim" / "share" / "rocket_sim"
    assert (share / "launch_configs" / "sim.launch.yaml").exists()
    assert (share / "launch_configs" / "rockets" / "ndrt_2020.yaml").exists()
    for name in (*NODES, "rocket-sim"):
        assert (workspace / "rocket_sim" / "lib" / "rocket_sim" / name).exists(), name
    out = sourced(workspace, "python -c 'import rocket_sim; print(rocket_sim.__file__)' && "
                             "rocket-sim validate --json", cwd=tmp_path)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    assert str(workspace) in out.stdout.splitlines()[0]  # the installed copy, not this checkout
    figures = json.loads(out.stdout.splitlines()[-1])
    assert figures["apogee_simulated_m"] > 1000


def sourced(workspace, command, cwd=None, timeout=300, background=False):
    """``command`` in bash with the venv and install/setup.bash sourced, on a DDS domain of its own."""
    env = dict(os.environ, FASTDDS_BUILTIN_TRANSPORTS="SHM", ROS_DOMAIN_ID=str(10 + (os.getpid() + 7) % 80),
               RCUTILS_COLORIZED_OUTPUT="0", AMENT_PREFIX_PATH=str(VENV), CMAKE_PREFIX_PATH=str(VENV))
    script = f"source {VENV}/bin/activate && source {workspace}/setup.bash && {command}"
    if background:
        return subprocess.Popen(["bash", "-c", script], cwd=cwd, env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    return subprocess.run(["bash", "-c", script], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def stop_group(proc):
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


@pytest.fixture(scope="module")
def ros2(workspace):
    if not CLI.exists():
        pytest.skip(f"the real ros2 command line is not here ({CLI} is missing): on a ROS 2 Jazzy install "
                    "use its own ros2")
    if not (VENV / "bin" / "ros2").exists():
        out = subprocess.run(["bash", str(CLI), str(VENV)], capture_output=True, text=True, timeout=600)
        assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    yield workspace
    # ros2 topic and ros2 action start a daemon that outlives them; the tests leave no process behind.
    sourced(workspace, "ros2 daemon stop", timeout=60)


def test_ros2_pkg_executables_and_interface_show(ros2):
    out = sourced(ros2, "ros2 pkg executables rocket_sim")
    assert out.returncode == 0, out.stderr
    assert NODES <= {line.split()[1] for line in out.stdout.splitlines() if line.startswith("rocket_sim ")}
    out = sourced(ros2, "ros2 interface show rocket_sim_msgs/action/RunMonteCarlo")
    assert out.returncode == 0 and "uint32 completed" in out.stdout and "float64 eta_s" in out.stdout, out.stderr


def test_ros2_run_flight_sim_publishes_a_valid_imu(ros2, tmp_path):
    sim = sourced(ros2, "ros2 run rocket_sim flight_sim --ros-args -p real_time_factor:=2.0", cwd=tmp_path,
                  background=True)
    try:
        out = sourced(ros2, "timeout 60 ros2 topic echo --once /imu/data sensor_msgs/msg/Imu", cwd=tmp_path)
    finally:
        stop_group(sim)
    assert out.returncode == 0, out.stdout + out.stderr
    imu = yaml.safe_load(out.stdout.split("---")[0])
    assert imu["header"]["frame_id"] == "base_link"
    assert set(imu["linear_acceleration"]) == {"x", "y", "z"} and len(imu["orientation_covariance"]) == 9
    assert imu["linear_acceleration"]["z"] > 9.0  # on the pad or under thrust: along the roll axis


def test_ros2_launch_ends_by_itself_with_a_complete_bag(ros2, tmp_path):
    from rosbag2_rules import check_bag
    bag = tmp_path / "launched"
    out = sourced(ros2, f"ros2 launch rocket_sim sim.launch.yaml real_time_factor:=10.0 bag:={bag}", cwd=tmp_path,
                  timeout=300)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    messages, store = check_bag(bag)
    names = [store.deserialize_cdr(raw, t).name for _, raw, t in messages["/flight_events"]]
    assert len(names) == 8 and names[0] == "liftoff" and names[-1] == "landed", names
    assert "forecast from the weather node" in out.stdout + out.stderr


def test_ros2_action_send_goal_equals_rocket_sim_montecarlo(ros2, tmp_path):
    graph = sourced(ros2, "ros2 launch rocket_sim montecarlo.launch.yaml", cwd=tmp_path, background=True)
    try:
        out = sourced(ros2, "timeout 240 ros2 action send_goal /run_montecarlo rocket_sim_msgs/action/RunMonteCarlo "
                            "'{n: 20, seed: 3}'", cwd=tmp_path)
    finally:
        stop_group(graph)
    assert out.returncode == 0 and "SUCCEEDED" in out.stdout, out.stdout[-3000:] + out.stderr[-3000:]
    # ros2cli indents only the first line of the result.
    result = yaml.safe_load(out.stdout.split("Result:", 1)[1].split("Goal finished", 1)[0].strip())
    stats = result["statistics"]
    from rocket_sim.io.profile import default_forecast_path
    cli = subprocess.run([shutil.which("rocket-sim", path=str(VENV / "bin")), "montecarlo", "-n", "20", "--seed", "3",
                          "--forecast", str(default_forecast_path()), "--out", str(tmp_path / "mc"), "--json"],
                         capture_output=True, text=True, timeout=300)
    assert cli.returncode == 0, cli.stderr
    expected = json.loads(cli.stdout)
    assert stats["n"] == expected["n"] == 20
    assert stats["mean_east"] == pytest.approx(expected["landing_mean_east_m"], abs=1e-3)
    assert stats["mean_north"] == pytest.approx(expected["landing_mean_north_m"], abs=1e-3)
    assert stats["apogee_mean"] == pytest.approx(expected["apogee_mean_m"], abs=1e-3)
