"""Flight logs: parsers on real logs (values checked independently), bags, and the comparison."""
import copy
import csv
import math
from pathlib import Path

import numpy as np
import pytest

from rocket_sim import default_rocket_path, fly, load_rocket
from rocket_sim.analysis.compare import compare, damped_sinusoid, fit_oscillation, log_from_result
from rocket_sim.core.atmosphere import Atmosphere, Profile
from rocket_sim.io.errors import InputError
from rocket_sim.io.logs import load_log

DATA = Path(__file__).resolve().parent.parent / "rocket_sim" / "data" / "flights"
RAVEN = DATA / "ndrt_2020" / "raven_flight_data.csv"
CATS = DATA / "hedy_2025" / "cats_imu.csv"


def raven_columns():
    with open(RAVEN) as fh:
        rows = list(csv.DictReader(fh, skipinitialspace=True))
    t_a = np.array([float(r["Time-Axial Accel (Gs)"]) for r in rows])
    a = np.array([float(r["Axial Accel (Gs)"]) for r in rows])
    t_h = np.array([float(r["Time (s)"]) for r in rows])
    h = np.array([float(r["Altitude (Ft-AGL)"]) for r in rows])
    return t_a, a, t_h, h


def test_raven_log_units_launch_burnout_peak_and_apogee():
    log = load_log(RAVEN)
    t_a, a, t_h, h = raven_columns()
    np.testing.assert_allclose(log.specific_force[:, 2], a * 9.80665)
    np.testing.assert_allclose(log.altitude, h * 0.3048)
    # The first rise: the first sample of a run of five above the pad reading + 0.3 g.
    pad = np.median(a[t_a < 0.1])
    rising = np.flatnonzero(np.convolve(a > pad + 0.3, np.ones(5), "valid") == 5)[0]
    assert abs(log.launch_time - t_a[rising]) < 0.05
    from rocket_sim.analysis.compare import burnout_time
    assert burnout_time(log) == pytest.approx(3.433, abs=0.3)  # the L1395's published burn time
    assert log.apogee()[1] == pytest.approx(h.max() * 0.3048)
    assert np.max(log.specific_force[:, 2]) == pytest.approx(a.max() * 9.80665)


def test_cats_log_axes_are_mapped_and_read_g_at_rest():
    log = load_log(CATS)
    with open(CATS) as fh:
        first = next(csv.DictReader(fh))
    ax, ay, az = (float(first[k]) for k in ("Ax", "Ay", "Az"))
    assert tuple(log.specific_force[0]) == pytest.approx((ax, az, -ay))
    rest = log.accel_time < log.launch_time - 0.2
    mean = log.specific_force[rest].mean(axis=0)
    assert np.linalg.norm(mean) == pytest.approx(9.81, abs=0.3)
    assert mean[2] > 9.0  # along the roll axis, upwards, on the rail
    assert log.pressure is not None and log.pressure[0] == pytest.approx(99619.0)
    assert np.all(np.isfinite(log.angular_rate))


def test_bad_logs_give_clear_errors(tmp_path):
    bad = tmp_path / "raven.csv"
    bad.write_text("Time-Axial Accel (Gs), Axial Accel (Gs), bILBA, Time (s)\n0,1,b0,0\n")
    with pytest.raises(InputError, match=r"raven.csv: unrecognised log format \(columns: Time-Axial Accel"):
        load_log(bad)
    with pytest.raises(InputError, match=r"raven.csv: not a Featherweight Raven export log"):
        load_log(bad, kind="raven")
    unknown = tmp_path / "x.csv"
    unknown.write_text("a,b\n1,2\n")
    with pytest.raises(InputError, match="unrecognised log format"):
        load_log(unknown)
    with pytest.raises(InputError, match="unknown log kind 'bogus'"):
        load_log(unknown, kind="bogus")
    mapped = tmp_path / "map.yaml"
    mapped.write_text("time: {column: a}\naccel: {unit: furlongs, z: {column: b}}\n")
    with pytest.raises(InputError, match="unknown unit 'furlongs'"):
        load_log(unknown, columns=mapped)


def test_rdas_style_export_through_its_column_map(tmp_path):
    path = tmp_path / "rdas.csv"
    path.write_text("time,accel,lateral_x,lateral_y,altitude\n0.0,1.0,0.0,0.0,0\n0.1,1.0,0.1,-0.1,0\n"
                    "0.2,8.0,0.2,0.0,3\n0.3,8.5,-0.2,0.1,12\n0.4,8.2,0.0,0.0,30\n")
    log = load_log(path, kind="rdas")
    assert log.specific_force[2] == pytest.approx([0.2 * 9.80665, 0.0, 8.0 * 9.80665])
    assert log.altitude[-1] == pytest.approx(30 * 0.3048)
    assert log.launch_time == pytest.approx(0.1)


def test_truncated_rows_import_with_a_warning(tmp_path):
    path = tmp_path / "cats_imu.csv"
    lines = CATS.read_text().splitlines()[:400]
    lines[200] = lines[200].rsplit(",", 3)[0]  # a row cut short
    path.write_text("\n".join(lines) + "\n")
    (tmp_path / "cats_baro.csv").write_text((DATA / "hedy_2025" / "cats_baro.csv").read_text())
    log = load_log(path)
    said = [w for w in log.warnings if "rows without a value skipped" in w]
    assert len(said) == 1 and said[0].startswith("gyro: 1 rows")
    assert log.angular_rate.shape[0] == 398 and log.specific_force.shape[0] == 399


def test_log_to_bag_round_trip_with_an_independent_reader(tmp_path):
    pytest.importorskip("rclpy")
    pytest.importorskip("rocket_sim_msgs")
    from rosbag2_rules import check_bag

    from rocket_sim.ros.log_bag import log_to_bag
    log = load_log(RAVEN)
    log_to_bag(log, tmp_path / "raven")
    messages, store = check_bag(tmp_path / "raven")
    imu = [(stamp, store.deserialize_cdr(raw, t)) for stamp, raw, t in messages["/imu/data"]]
    header_ns = np.array([m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, m in imu])
    # Valid ROS times from the first sample on, and each message logged at its own header stamp.
    assert header_ns[0] == 0 and np.all(np.diff(header_ns) > 0)
    np.testing.assert_array_equal([stamp for stamp, _ in imu], header_ns)
    np.testing.assert_allclose(header_ns * 1e-9, log.accel_time - log.accel_time[0], atol=1e-9)
    np.testing.assert_allclose([m.linear_acceleration.z for _, m in imu], log.specific_force[:, 2])
    altitudes = [(stamp, store.deserialize_cdr(raw, t)) for stamp, raw, t in messages["/altitude"]]
    np.testing.assert_allclose([m.altitude for _, m in altitudes], log.altitude)
    # Stamped: a subscriber to several topics can put it in order with the others.
    assert [stamp for stamp, _ in altitudes] == [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, m in altitudes]
    np.testing.assert_allclose([stamp * 1e-9 for stamp, _ in altitudes], log.baro_time - log.accel_time[0], atol=1e-9)
    events = {store.deserialize_cdr(raw, t).name: stamp for stamp, raw, t in messages["/flight_events"]}
    assert events["liftoff"] * 1e-9 == pytest.approx(log.launch_time - log.accel_time[0], abs=1e-9)


def test_a_bag_from_before_the_stamped_altitude_reads_the_same(tmp_path):
    """Bags written before rocket_sim_msgs/Altitude carry std_msgs/Float64 on /altitude, its time the
    bag's log time: read back as the same log as today's bag of it."""
    pytest.importorskip("rocket_sim_msgs")
    from std_msgs.msg import Float64

    from rocket_sim.io.bag import BagWriter
    from rocket_sim.ros.log_bag import bag_to_log, log_messages, log_to_bag
    from rocket_sim.ros.messages import type_name
    log = load_log(RAVEN)
    with BagWriter(tmp_path / "old") as bag:
        for t, topic, msg in log_messages(log):
            if topic == "/altitude":
                msg = Float64(data=msg.altitude)
            if topic not in bag.topics:
                bag.add_topic(topic, type_name(type(msg)))
            bag.write(topic, msg, round(t * 1e9))
    old, new = bag_to_log(tmp_path / "old"), bag_to_log(log_to_bag(log, tmp_path / "new"))
    np.testing.assert_array_equal(old.altitude, new.altitude)
    np.testing.assert_array_equal(old.baro_time, new.baro_time)
    assert old.apogee() == new.apogee()


@pytest.fixture(scope="module")
def simulated():
    config = load_rocket(default_rocket_path())
    z = np.array([0.0, 500.0, 2000.0, 5000.0])
    return log_from_result(fly(config, Atmosphere(0.0, Profile(z, [6.0, 7.0, 8.0, 10.0], [0.0] * 4))))


def test_a_simulation_compared_with_itself_has_no_error_or_lag(simulated):
    f = compare(simulated, simulated)
    assert f["time_shift_s"] == 0.0 and f["altitude_rms_error_m"] == 0.0
    assert f["axial_gain"] == pytest.approx(1.0) and f["lateral_lag_s"] == 0.0
    assert f["apogee_measured_m"] == f["apogee_simulated_m"]
    assert f["lateral_frequency_measured_hz"] > 0.5  # the crosswind makes it weathercock


def test_known_shift_and_gain_are_recovered(simulated):
    measured = copy.deepcopy(simulated)
    for name in ("accel_time", "gyro_time", "baro_time"):
        setattr(measured, name, getattr(measured, name) + 0.37)
    measured.specific_force = measured.specific_force * 1.05
    f = compare(measured, simulated)
    assert f["time_shift_s"] == pytest.approx(0.37, abs=1e-3)
    assert f["axial_gain"] == pytest.approx(1.05, rel=1e-3)
    assert abs(f["lateral_lag_s"]) < 2e-3
    assert f["altitude_rms_error_m"] < 0.5


def test_damped_sinusoid_fit_recovers_its_parameters():
    t = np.linspace(0.0, 2.0, 2001)
    amplitude, zeta, f_natural = 2.5, 0.15, 3.0
    y = damped_sinusoid(t, amplitude, zeta, 2 * math.pi * f_natural, 0.9, 0.3)
    y = y + np.random.default_rng(0).normal(0.0, 0.02, t.size)
    osc = fit_oscillation(t, y)
    assert osc.amplitude == pytest.approx(amplitude, rel=0.02)
    assert osc.damping_ratio == pytest.approx(zeta, rel=0.02)
    assert osc.frequency_hz == pytest.approx(f_natural * math.sqrt(1 - zeta**2), rel=0.02)


NDRT_ROCKET = DATA.parent.parent.parent / "launch_configs" / "rockets" / "ndrt_2020.yaml"
HEDY_ROCKET = DATA.parent / "fleet" / "hedy" / "hedy.yaml"
SHIPPED = [(DATA / "ndrt_2020" / "raven_flight_data.csv", NDRT_ROCKET, 1320.3),
           (DATA / "hedy_2025" / "cats_imu.csv", HEDY_ROCKET, 5231.5),
           (DATA.parent.parent.parent / "bags" / "ndrt_2020_raven", NDRT_ROCKET, 1320.3),
           (DATA.parent.parent.parent / "bags" / "hedy_2025_cats", HEDY_ROCKET, 5231.5)]
"""Each log and bag with its rocket and its flight's published apogee (the NDRT file's maximum,
4331.9 ft; RocketPy's 5231.5 m for Hedy, from the CATS computer's filtered altitude)."""


@pytest.mark.parametrize("source, rocket, published", SHIPPED, ids=[s.name for s, _, _ in SHIPPED])
def test_compare_runs_on_every_shipped_log_and_bag(source, rocket, published):
    import json
    import subprocess
    import sys
    if source.is_dir():
        pytest.importorskip("rosbags")
    out = subprocess.run([sys.executable, "-m", "rocket_sim.cli", "compare", str(source), "--sim", str(rocket),
                          "--json"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    figures = json.loads(out.stdout)  # stdout is JSON alone: warnings go to stderr
    # The raw barometer of Hedy's CATS reads its apogee within 0.5 % of the filtered figure published.
    assert figures["apogee_highest_sample_measured_m"] == pytest.approx(published, rel=0.005)
    assert 0.0 < figures["altitude_rms_error_m"] < 0.1 * published


def test_pressure_only_log_gets_its_altitude_from_the_standard_atmosphere():
    from rocket_sim.core.atmosphere import standard_atmosphere
    from rocket_sim.io.logs.flight_log import FlightLog
    z = np.array([100.0, 400.0, 1500.0, 900.0])
    log = FlightLog("baro", baro_time=np.arange(4.0), pressure=standard_atmosphere(z)[1])
    np.testing.assert_allclose(log.altitude, z - z[0], atol=0.05)
    assert any("derived from pressure" in w for w in log.warnings)


def test_a_still_simulated_lateral_axis_is_no_oscillation_not_a_fitted_one(simulated):
    # In still air, off a vertical tower, nothing pushes the rocket sideways: no lateral signal.
    still = log_from_result(fly(load_rocket(default_rocket_path())))
    figures = compare(simulated, still)
    assert "lateral_frequency_simulated_hz" not in figures and "lateral_lag_s" not in figures
    assert "no simulated lateral oscillation" in figures["lateral_note"]


def altosui_export(log, path, shift=0.0):
    """An AltosUI 'Export CSV' of a FlightLog, written as AltosUI writes it: the header as a '#'
    line, cells padded with spaces, acceleration zeroed on the pad (specific force less 1 g), and
    every sample written twice (AltosUI writes one row per received record, several at one time;
    the first here is a stale one, as when a record updates only part of the state)."""
    header = ("#version,serial,flight,call,time,clock,rssi,lqi,state,state_name,acceleration,pressure,altitude,"
              "height,accel_speed,baro_speed,temperature,battery_voltage,drogue_voltage,main_voltage")
    rows = [header]
    previous = (0.0, log.pressure[0], log.altitude[0], 0.0)
    for t, a, p, h, v in zip(log.accel_time, log.specific_force[:, 2], log.pressure, log.altitude, log.velocity):
        for acc, pres, height, speed in (previous, (a - 9.80665, p, h, v)):
            rows.append(f"6, 1234, 3,N0CALL, {t + shift:8.3f}, {t:8.2f},    0,   0, 3,   boost, {acc:8.3f}, "
                        f"{pres:10.2f}, {height + 200.0:8.2f}, {height:8.3f}, {speed:8.2f}, {speed:8.2f}, 21.0, 3.9, 3.8, 3.8")
        previous = (a - 9.80665, p, h, v)
    path.write_text("\n".join(rows) + "\n")
    return path


def test_an_altosui_export_reads_as_altosui_writes_it(simulated, tmp_path):
    log = load_log(altosui_export(simulated, tmp_path / "altos.csv", shift=-1.25))
    # One sample per repeated time, the last: the times as written (to the millisecond; two integrator
    # steps closer than that are one time in the file).
    written = np.round(simulated.accel_time - 1.25, 3)
    last = np.r_[written[1:] != written[:-1], True]
    assert log.accel_time.size == last.sum()
    np.testing.assert_allclose(log.specific_force[:, 2], simulated.specific_force[last, 2], atol=1e-3)
    np.testing.assert_allclose(log.altitude, simulated.altitude[last], atol=1e-3)
    f = compare(log, simulated)
    assert f["time_shift_s"] == pytest.approx(-1.25, abs=1e-3)
    assert f["apogee_measured_m"] == pytest.approx(f["apogee_simulated_m"], abs=1e-2)
    assert f["max_acceleration_measured_mps2"] == pytest.approx(f["max_acceleration_simulated_mps2"], rel=1e-3)


def test_an_altitude_only_log_is_aligned_on_the_climb(simulated):
    from rocket_sim.io.logs.flight_log import FlightLog
    # A barometric altimeter at 20 Hz with 0.5 m noise, its clock started 7.3 s before the simulation's.
    rng = np.random.default_rng(3)
    t = np.arange(simulated.baro_time[0], simulated.baro_time[-1], 0.05)
    z = np.interp(t, simulated.baro_time, simulated.altitude) + rng.normal(0.0, 0.5, t.size)
    log = FlightLog("altimeter", baro_time=t + 7.3, altitude=z)
    f = compare(log, simulated)
    assert f["alignment"] == "altitude"
    assert f["time_shift_s"] == pytest.approx(7.3, abs=0.05)
    assert f["apogee_measured_m"] == pytest.approx(f["apogee_simulated_m"], abs=2.0)
    assert f["time_to_apogee_measured_s"] == pytest.approx(f["time_to_apogee_simulated_s"], abs=0.1)
    assert f["altitude_rms_error_m"] < 1.0
    assert f["velocity_source_measured"].startswith("altitude rate")
    assert f["max_velocity_measured_mps"] == pytest.approx(f["max_velocity_simulated_mps"], rel=0.05)
    assert "max_acceleration_measured_mps2" not in f and "no acceleration" in f["lateral_note"]


def test_table_8_rows_of_a_flight_against_its_own_accelerometer(simulated):
    from rocket_sim.io.logs.flight_log import FlightLog
    # The simulation's accelerometer and altitude alone, as a log: its velocities come from integrating
    # the axial specific force less g, which for this near-vertical boost must give the simulation's speed.
    log = FlightLog("log", accel_time=simulated.accel_time, specific_force=simulated.specific_force,
                    baro_time=simulated.baro_time, altitude=simulated.altitude, landing=(-71.0, 1042.0))
    f = compare(log, simulated)
    assert f["velocity_source_measured"] == "integrated accelerometer"
    assert f["tower_clear_velocity_measured_mps"] == pytest.approx(f["tower_clear_velocity_simulated_mps"], rel=0.02)
    assert f["max_velocity_measured_mps"] == pytest.approx(f["max_velocity_simulated_mps"], rel=0.01)
    assert f["flight_time_measured_s"] == pytest.approx(f["flight_time_simulated_s"], abs=0.5)
    east, north = simulated.landing
    assert f["landing_difference_m"] == pytest.approx(math.hypot(east + 71.0, north - 1042.0))


def test_validate_and_compare_share_one_maximum_acceleration():
    from rocket_sim.analysis.compare import max_acceleration
    from rocket_sim.analysis.validation import ndrt_2020
    figures, result, log = ndrt_2020()
    compared = compare(log, log_from_result(result))
    assert figures["max_axial_accel_measured_mps2"] == compared["max_acceleration_measured_mps2"]
    assert figures["max_axial_accel_simulated_mps2"] == pytest.approx(compared["max_acceleration_simulated_mps2"],
                                                                      rel=1e-3)
    # The 0.05 s running median removes a single-sample spike, not the boost's peak.
    spiked = copy.deepcopy(log)
    spiked.specific_force[np.argmax(spiked.specific_force[:, 2]) + 50, 2] = 500.0
    assert max_acceleration(spiked) == max_acceleration(log)
