"""Sensor models (rocket_sim.stochastic.sensors) against their closed forms: noise of a noise density,
quantisation, a first-order lag's step response, the static port's error, saturation, a GNSS receiver's
latency and loss of lock; and the same seed giving the same readings."""
import math
from dataclasses import replace

import numpy as np
import pytest

from rocket_sim.core.constants import G0
from rocket_sim.flight.telemetry import Sample
from rocket_sim.stochastic.sensors import Barometer, Gnss, Imu, Magnetometer, SensorModel, SensorSuite

P0 = 101325.0


def sample(t, pressure=P0, force=(0.0, 0.0, G0), omega=(0.0, 0.0, 0.0), position=(0.0, 0.0, 0.0), q=0.0,
           quaternion=(1.0, 0.0, 0.0, 0.0)):
    return Sample(t, "rocket", "coast", np.array(position, float), np.zeros(3), np.array(quaternion, float),
                  np.array(omega, float), np.array(force, float), pressure, 0.0, q)


def readings(model, samples, kind):
    return [r for s in samples for r in model.read(s) if r.kind == kind]


def only(**parts):
    return SensorSuite(**{"barometer": None, "imu": None, "gnss": None, **parts})


def test_barometer_noise_and_resolution():
    baro = Barometer(rate_hz=100.0, noise_pa=3.0, resolution_pa=1.5, lag_s=0.0)
    got = np.array([r.value for r in readings(SensorModel(only(barometer=baro), seed=4),
                                              [sample(k * 0.01) for k in range(20000)], "pressure")])
    assert got.size == 20000
    np.testing.assert_allclose(got / 1.5, np.round(got / 1.5), atol=1e-9)  # on the quantisation grid
    # Quantisation adds step^2 / 12 to the variance (Sheppard): sqrt(9 + 0.1875).
    assert got.std() == pytest.approx(math.sqrt(9.0 + 1.5**2 / 12), rel=0.03)
    assert got.mean() == pytest.approx(P0, abs=0.1)


def test_barometer_lag_is_a_first_order_step_response():
    baro = Barometer(rate_hz=100.0, noise_pa=0.0, resolution_pa=0.0, lag_s=0.2)
    model = SensorModel(only(barometer=baro))
    steps = [sample(0.0)] + [sample(k * 0.01, pressure=P0 - 1000.0) for k in range(1, 101)]
    got = np.array([r.value for r in readings(model, steps, "pressure")])
    t = np.arange(101) * 0.01
    np.testing.assert_allclose(got, P0 - 1000.0 * (1.0 - np.exp(-t / 0.2)), atol=1e-6)


def test_the_static_port_reads_off_by_its_coefficient_times_the_dynamic_pressure():
    baro = Barometer(rate_hz=10.0, noise_pa=0.0, resolution_pa=0.0, lag_s=0.0, static_error=-0.03)
    (r,) = readings(SensorModel(only(barometer=baro)), [sample(0.0, q=40000.0)], "pressure")
    assert r.value == pytest.approx(P0 - 1200.0) and r.truth == P0


def test_imu_noise_density_bias_and_saturation():
    imu = Imu(rate_hz=200.0, accel_noise_density=0.01, accel_bias=0.2, accel_range=16 * G0, gyro_noise_density=1e-3,
              gyro_bias=0.0)
    model = SensorModel(only(imu=imu), seed=9)
    got = readings(model, [sample(k * 0.005, force=(0.0, 0.0, 20 * G0), omega=(1.0, 0.0, 0.0)) for k in range(8000)],
                   "imu")
    accel = np.array([r.value[0] for r in got])
    gyro = np.array([r.value[1] for r in got])
    assert np.all(accel[:, 2] == 16 * G0)  # clipped at the range
    sd = 0.01 * math.sqrt(100.0)  # density * sqrt(rate / 2)
    assert accel[:, :2].std(axis=0) == pytest.approx([sd, sd], rel=0.05)
    np.testing.assert_allclose(accel[:, :2].mean(axis=0), model.bias[:2], atol=4 * sd / math.sqrt(8000))
    assert gyro[:, 0].mean() == pytest.approx(1.0, abs=1e-3) and gyro[:, 0].std() == pytest.approx(1e-2, rel=0.05)


def test_each_sensor_at_its_own_rate():
    suite = SensorSuite(Barometer(rate_hz=20.0), Imu(rate_hz=100.0), Gnss(rate_hz=5.0, latency_s=0.0),
                        Magnetometer(rate_hz=50.0))
    model = SensorModel(suite)
    counts = {}
    for k in range(200):  # 2 s at a 100 Hz tick
        for r in model.read(sample(k * 0.01)):
            counts[r.kind] = counts.get(r.kind, 0) + 1
    assert counts == {"pressure": 40, "imu": 200, "fix": 10, "magnetic": 100}


def test_gnss_latency_and_no_fix_under_high_acceleration():
    gnss = Gnss(rate_hz=10.0, horizontal_sd=0.0, vertical_sd=0.0, latency_s=0.2, max_acceleration=4 * G0,
                reacquire_s=1.0)
    model = SensorModel(only(gnss=gnss))
    fixes = []
    for k in range(500):
        t = k * 0.01
        boost = 1.0 <= t < 2.0
        for r in model.read(sample(t, force=(0.0, 0.0, 10 * G0 if boost else G0), position=(0.0, 0.0, 10.0 * t))):
            fixes.append(r)
    assert all(r.t_out - r.t == pytest.approx(0.2) for r in fixes)
    times = np.array([r.t for r in fixes])
    assert not np.any((times >= 1.0) & (times < 3.0))  # lost in the boost, a second to reacquire
    assert times.min() == 0.0 and np.any(np.isclose(times, 3.0))
    np.testing.assert_allclose([r.value[2] for r in fixes], 10.0 * times, atol=1e-9)


def test_the_magnetometer_reads_the_field_on_the_body_axes():
    mag = Magnetometer(rate_hz=10.0, field_enu=(0.0, 2e-5, -4e-5), noise_t=0.0)
    # The body turned 90 degrees about up: its x axis points north.
    turned = (math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4))
    (r,) = readings(SensorModel(only(magnetometer=mag)), [sample(0.0, quaternion=turned)], "magnetic")
    np.testing.assert_allclose(r.value, [2e-5, 0.0, -4e-5], atol=1e-12)


def test_the_same_seed_the_same_readings():
    suite = replace(SensorSuite(), magnetometer=Magnetometer())
    runs = []
    for seed in (3, 3, 4):
        model = SensorModel(suite, seed=seed)
        runs.append([(r.kind, r.t, np.array(r.value, dtype=object).tolist()) for k in range(100)
                     for r in model.read(sample(k * 0.01))])
    assert runs[0] == runs[1] and runs[0] != runs[2]


@pytest.mark.parametrize("text, message", [
    ("imu: {rate: 20}\n", "imu.rate: unknown key (known here: accel_bias"),
    ("imu: {rate_hz: 0}\n", "imu.rate_hz: must be positive, got 0"),
    ("barometer: {noise_pa: -1}\n", "barometer.noise_pa: must be at least 0, got -1"),
    ("gnss: 3\n", "gnss: expected a mapping of the gnss's fields, or false for none; got 3"),
    ("magnetometer: {field_enu: [1, 2]}\n", "magnetometer.field_enu: expected 3 numbers"),
    ("lidar: {}\n", "lidar: unknown key (known here: barometer, gnss, imu, magnetometer)"),
])
def test_a_bad_sensors_file_names_the_file_and_the_key(tmp_path, text, message):
    from rocket_sim.io.errors import InputError
    from rocket_sim.io.sensors import load_sensors
    path = tmp_path / "sensors.yaml"
    path.write_text(text)
    with pytest.raises(InputError) as error:
        load_sensors(path)
    assert str(error.value).startswith(f"{path}: {message}")


def test_a_sensors_file_reads_as_written(tmp_path):
    from rocket_sim.io.sensors import load_sensors
    path = tmp_path / "sensors.yaml"
    path.write_text("barometer: {rate_hz: 20, static_error: -0.02}\nmagnetometer: {}\ngnss: false\n")
    suite = load_sensors(path)
    assert suite.barometer == Barometer(rate_hz=20.0, static_error=-0.02) and suite.gnss is None
    assert suite.imu == Imu() and suite.magnetometer == Magnetometer()
