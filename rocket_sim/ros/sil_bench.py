"""flight_sim in the loop with the example flight computer, measured (``rocket-sim bench --sil``): in
lockstep (the reference: what the flight software decides when time waits for it), then at real-time
factors, where commands are applied at the tick after they arrive. Each run's figures: the drogue's
time after the true apogee, the main's altitude, the apogee against the air brakes' target, and the
commands' latencies as flight_sim reports them. A benchmark's figures, printed, not a test's bounds."""
from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

from rclpy.serialization import deserialize_message
from rocket_sim_msgs.msg import FlightEvent

from rocket_sim.io.config import default_rocket_path

BRAKED = default_rocket_path().parent / "paper_l730_air_brakes.yaml"
TARGET_M, MAIN_M = 3500.0, 300.0


def _events(bag: Path) -> dict:
    from rosbags.rosbag2 import Reader
    with Reader(bag) as reader:
        connections = [c for c in reader.connections if c.topic == "/flight_events"]
        return {(m := deserialize_message(bytes(raw), FlightEvent)).name: m
                for _, _, raw in reader.messages(connections=connections)}


def fly(lockstep: bool, factor: float, workdir: Path) -> dict:
    """One flight of the braked demo rocket with avionics_example; its events and flight_sim's report."""
    env = {**os.environ, "FASTDDS_BUILTIN_TRANSPORTS": "SHM", "ROS_DOMAIN_ID": str(os.getpid() % 80 + 10),
           "RCUTILS_COLORIZED_OUTPUT": "0"}
    binaries = Path(sys.executable).parent
    bag = workdir / f"{'lockstep' if lockstep else f'x{factor:g}'}"
    computer = subprocess.Popen([str(binaries / "avionics_example"), "--ros-args", "-p", f"target_apogee:={TARGET_M}",
                                 "-p", f"main_altitude:={MAIN_M}"], env=env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.STDOUT)
    try:
        sim = subprocess.run([str(binaries / "flight_sim"), "--ros-args", "-p", f"rocket:={BRAKED}", "-p",
                              "external_recovery:=true", "-p", f"lockstep:={str(lockstep).lower()}", "-p",
                              f"real_time_factor:={factor}", "-p", f"bag:={bag}", "-p", "weather_timeout:=0.0"],
                             env=env, capture_output=True, text=True, timeout=3600)
    finally:
        computer.send_signal(signal.SIGINT)
        computer.wait(timeout=30)
    report = re.search(r"in the loop: (.*)", sim.stdout + sim.stderr)
    return {"status": sim.returncode, "report": report.group(1) if report else (sim.stdout + sim.stderr)[-500:],
            "events": _events(bag) if sim.returncode == 0 else {}}


def run(factors: tuple[float, ...] = (10.0, 1.0)) -> int:
    print(f"flight_sim in the loop with avionics_example (paper_l730_air_brakes, still air, 100 Hz ticks; target "
          f"apogee {TARGET_M:g} m, main at {MAIN_M:g} m):")
    with tempfile.TemporaryDirectory() as tmp:
        for lockstep, factor in [(True, 0.0)] + [(False, f) for f in factors]:
            measured = fly(lockstep, factor, Path(tmp))
            label = "lockstep" if lockstep else f"{factor:g}x real time"
            e = measured["events"]
            if not {"apogee", "drogue", "main"} <= set(e):
                print(f"  {label}: status {measured['status']}, {measured['report']}")
                continue
            stamp = {name: m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for name, m in e.items()}
            print(f"  {label}: apogee {e['apogee'].position.z:.1f} m ({100 * (e['apogee'].position.z / TARGET_M - 1):+.2f} %"
                  f" of the target), drogue {stamp['drogue'] - stamp['apogee']:+.3f} s after it, main at "
                  f"{e['main'].position.z:.1f} m; {measured['report']}")
    return 0
