"""A flight flown one control period at a time (rocket_sim.flight.stepper): the same flight as flown at
once, parachutes opened by command, commands refused with their reason, air brakes behind an actuator."""
from dataclasses import replace

import numpy as np
import pytest

from rocket_sim.core.atmosphere import Atmosphere
from rocket_sim.core.rocket import DragDevice
from rocket_sim.flight.scenarios import fly
from rocket_sim.flight.stepper import Actuator, Stepper
from rocket_sim.io.config import default_rocket_path, load_rocket
from rocket_sim.io.profile import default_forecast_path, load_forecast

PERIOD = 0.01


@pytest.fixture(scope="module")
def demo():
    config = load_rocket(default_rocket_path())
    return config, Atmosphere(config.site.altitude, load_forecast(default_forecast_path(), config.site))


def flown(stepper, command=lambda s: None, period=PERIOD):
    k = 0
    while not stepper.landed:
        k += 1
        stepper.advance(k * period)
        command(stepper)
    return {e.name: e for e in stepper.events}


def test_a_flight_flown_in_stretches_is_the_flight_flown_at_once(demo):
    config, air = demo
    whole = {e.name: e for e in fly(config, air).bodies["rocket"].events}
    stepped = flown(Stepper(config, air))
    assert list(stepped) == list(whole)
    for name, event in whole.items():
        # Each stretch's last step is cut to its end: the steps differ, the flight within the tolerance.
        assert stepped[name].t == pytest.approx(event.t, abs=0.01), name
        np.testing.assert_allclose(stepped[name].position, event.position, atol=0.5, err_msg=name)


def test_commanded_parachutes_fly_the_description_when_commanded_at_its_triggers(demo):
    config, air = demo
    drogue, main = config.rocket.recovery.parachutes

    def computer(s):
        if "drogue" not in s.open and any(e.name == "apogee" for e in s.events):
            assert s.deploy(drogue.name) is None
        if s.open == [drogue.name] and s.y[2] <= main.deploy_altitude:
            assert s.deploy(main.name) is None
    whole = {e.name: e for e in fly(config, air).bodies["rocket"].events}
    stepped = flown(Stepper(config, air, external_recovery=True), computer)
    assert "main_trigger" not in stepped  # the description's trigger is off
    # A command is taken at the next period: the deployments are up to one period late.
    assert 0 <= stepped["drogue"].t - whole["drogue"].t <= PERIOD + 1e-9
    assert 0 <= stepped["main"].t - whole["main"].t <= PERIOD + 1e-9
    assert abs(stepped["main"].position[2] - main.deploy_altitude) < 0.5  # 20 m/s for a period at most
    np.testing.assert_allclose(stepped["landed"].position[:2], whole["landed"].position[:2], atol=2.0)


def test_without_commands_the_external_recovery_falls_ballistic(demo):
    config, air = demo
    stepped = flown(Stepper(config, air, external_recovery=True), period=0.1)
    ballistic = {e.name: e for e in fly(config, air, scenario="parachute_failure").bodies["rocket"].events}
    assert not {"drogue", "main"} & set(stepped)
    assert stepped["landed"].t == pytest.approx(ballistic["landed"].t, abs=0.1)


def test_commands_refused_with_their_reason(demo):
    config, air = demo
    s = Stepper(config, air)
    assert s.deploy("main") == "before liftoff"
    assert "no parachute 'reserve'" in s.deploy("reserve") and "drogue, main" in s.deploy("reserve")
    assert s.air_brakes(0.5) == "the description has no commanded drag device"
    flown(s, period=0.1)
    assert s.deploy("drogue") == "the rocket has landed"
    s = Stepper(config, air)
    while not s.open:
        s.advance(s.t + 0.1)
    assert s.deploy("drogue") == "drogue is already open"


def test_a_commanded_device_reads_from_the_description(tmp_path):
    import yaml
    text = yaml.safe_load(default_rocket_path().read_text())
    text["drag_devices"] = [{"name": "brakes", "c_d": 1.1, "area": 0.005, "commanded": {"rate": 4.0, "latency": 0.05}}]
    text["motor"]["file"] = str((default_rocket_path().parent / text["motor"]["file"]).resolve())
    path = tmp_path / "braked.yaml"
    path.write_text(yaml.safe_dump(text))
    (device,) = load_rocket(path).rocket.drag_devices
    assert (device.commanded, device.cda, device.rate, device.latency) == (True, pytest.approx(0.0055), 4.0, 0.05)


def test_the_actuator_follows_its_command_after_the_latency_at_its_rate():
    a = Actuator(cda=0.01, rate=2.0, latency=0.1)
    a.command(1.0, 1.0)
    times = np.arange(1.0, 2.0, 0.01)
    middles = [a.move(t, t + 0.01) for t in times]
    # Closed form: still until 1.1 s, then 2 per second to full at 1.6 s; each stretch at its middle.
    expected = np.clip(2.0 * (times + 0.005 - 1.1), 0.0, 1.0)
    np.testing.assert_allclose(middles, expected, atol=1e-9)
    a.command(2.0, 7.0)  # beyond its travel: held at the stop
    a.move(2.1, 2.2)
    assert a.target == 1.0


def test_commanded_air_brakes_open_from_burnout_fly_as_the_same_brakes_timed(demo):
    """Two paths to the same drag: the phases' device drag of a timed device, and the stepper's
    commanded fraction added to every phase."""
    config, air = demo
    cda = 0.004
    timed = replace(config, rocket=replace(config.rocket, drag_devices=(DragDevice("brakes", cda),)))
    commanded = replace(config, rocket=replace(config.rocket, drag_devices=(
        DragDevice("brakes", cda, commanded=True),)))
    whole = {e.name: e for e in fly(timed, air).bodies["rocket"].events}
    burnout = config.rocket.burnout_time

    def computer(s):  # at the period's end nearest the burnout (3.770001 s: 1 us early)
        if abs(s.t - burnout) < PERIOD / 2:
            assert s.air_brakes(1.0) is None
    stepped = flown(Stepper(commanded, air), computer)
    plain = {e.name: e for e in fly(config, air).bodies["rocket"].events}
    assert stepped["apogee"].position[2] == pytest.approx(whole["apogee"].position[2], abs=1.0)
    assert stepped["apogee"].position[2] < plain["apogee"].position[2] - 100.0
    # In a flight without a flight computer a commanded device stays closed.
    assert fly(commanded, air).summary()["apogee_m"] == pytest.approx(plain["apogee"].position[2], abs=1e-6)
