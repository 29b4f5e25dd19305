"""Flight scenarios on the shipped example rockets, against physical expectations and Table 8."""
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from rocket_sim import fly, load_rocket
from rocket_sim.aero.descent import hanging_drag_area
from rocket_sim.core.atmosphere import Atmosphere, Profile
from rocket_sim.core.rocket import InitialState, LaunchSite, Parachute, Recovery
from rocket_sim.flight.scenarios import ScenarioError
from rocket_sim.io.errors import InputError

ROCKETS = Path(__file__).resolve().parent.parent / "launch_configs" / "rockets"


@pytest.fixture(scope="module")
def paper():
    return load_rocket(ROCKETS / "paper_l730.yaml")


@pytest.fixture(scope="module")
def windy():
    """Wind towards the north-east, stronger aloft."""
    z = np.array([0.0, 500.0, 2000.0, 5000.0])
    return Atmosphere(0.0, Profile(z, [2.0, 4.0, 7.0, 10.0], [3.0, 5.0, 9.0, 12.0]))


def _vacuum_apogee(rocket):
    """m: the apogee of the same rocket, thrust and mass flown straight up without air (g constant):
    an upper bound no flight in air can reach."""
    t = np.linspace(0.0, rocket.burnout_time, 20001)
    thrust = np.array([rocket.thrust(x)[0][0] for x in t])
    mass = np.array([rocket.mass_properties(x)[0][0] for x in t])
    a = thrust / mass - 9.80665
    v = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * np.diff(t))])
    z = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    return z[-1] + v[-1] ** 2 / (2 * 9.80665)


def test_paper_rocket_still_air_flight_as_the_readme_states_it(paper):
    """The description is an estimate (the paper publishes no masses or coefficients), not fitted to
    Table 8: the figures are the README's, and the physics bounds them. Drag keeps the apogee well
    under the vacuum one; still air off a vertical tower brings it down on the pad."""
    s = fly(paper).summary()
    assert s["apogee_m"] == pytest.approx(3904.9, abs=0.5) and s["time_to_apogee_s"] == pytest.approx(25.4, abs=0.05)
    assert s["apogee_m"] < _vacuum_apogee(paper.rocket)
    assert math.hypot(s["landing_east_m"], s["landing_north_m"]) < 1.0
    assert s["static_margin_cal"] > 1.0


def test_dual_deploy_descends_at_the_drogue_then_the_main_rate(paper):
    result = fly(paper, scenario="dual_deploy")
    body = result.bodies["rocket"]
    assert [ev.name for ev in body.events if ev.name in ("apogee", "drogue", "main", "landed")] == \
        ["apogee", "drogue", "main", "landed"]
    main = body.event("main")
    assert main.position[2] == pytest.approx(300.0, abs=1e-3)
    drogue_seg = next(s for s in body.segments if s.phase == "drogue")
    main_seg = next(s for s in body.segments if s.phase == "main")
    mass = drogue_seg.model.mass
    for seg, chute in ((drogue_seg, paper.rocket.recovery.parachutes[0]),
                       (main_seg, paper.rocket.recovery.parachutes[1])):
        z, vz = seg.solution.y[-1, 2] + 1.0, seg.solution.y[-1, 5] / mass
        rho = Atmosphere(0.0)(z)[0]
        # The canopy and the airframe hanging below it (the drogue's is the tumbling airframe itself).
        body = hanging_drag_area(paper.rocket.geometry.a_rb) if chute.body_cda is None else chute.body_cda
        assert -vz == pytest.approx(math.sqrt(2 * mass * 9.7995 / (rho * (chute.c_d * chute.area + body))), rel=0.02)
    assert paper.rocket.recovery.parachutes[0].body_cda == 0.0 and paper.rocket.recovery.parachutes[1].body_cda is None


def test_dual_deploy_refuses_a_single_parachute(paper, tmp_path):
    text = (ROCKETS / "paper_l730.yaml").read_text().replace(
        "    - {name: main, c_d: 1.4, diameter: 1.22, deploy: {altitude: 300.0}}\n", "")
    path = tmp_path / "single.yaml"
    path.write_text(text.replace("../motors/", str(ROCKETS.parent / "motors") + "/"))
    with pytest.raises(ScenarioError, match="dual_deploy needs a parachute at apogee followed by one at an altitude"):
        fly(load_rocket(path), scenario="dual_deploy")


def test_parachute_failure_lands_faster_and_elsewhere(paper, windy):
    ok = fly(paper, windy).summary()
    failed_result = fly(load_rocket(ROCKETS / "paper_l730_chute_failure.yaml"), windy)
    failed = failed_result.summary()
    assert failed["parachute_failed"] and not ok["parachute_failed"]
    assert failed["landing_speed_mps"] > 5 * ok["landing_speed_mps"]
    assert failed["flight_time_s"] < ok["flight_time_s"] / 2
    separation = math.hypot(failed["landing_east_m"] - ok["landing_east_m"], failed["landing_north_m"] - ok["landing_north_m"])
    assert separation > 100.0
    # Under parachutes the rocket drifts downwind (north-east) much further than falling ballistically.
    assert ok["landing_north_m"] > failed["landing_north_m"] and ok["landing_east_m"] > failed["landing_east_m"]
    assert failed_result.bodies["rocket"].segments[-1].phase == "ballistic"


def test_random_failure_follows_the_configured_probability(paper):
    from dataclasses import replace
    rocket = replace(paper.rocket, recovery=replace(paper.rocket.recovery, failure_probability=0.5))
    config = replace(paper, rocket=rocket, integration=replace(paper.integration, rtol=1e-4, atol=1e-4))
    rng = np.random.default_rng(3)
    outcomes = [fly(config, rng=rng).summary()["parachute_failed"] for _ in range(40)]
    assert 8 <= sum(outcomes) <= 32  # binomial(40, 0.5): outside this happens with p < 1e-4
    assert not fly(config).summary()["parachute_failed"]  # without rng a deterministic flight deploys


def test_two_stage_both_bodies_land_and_upper_climbs_higher():
    config = load_rocket(ROCKETS / "two_stage_example.yaml")
    result = fly(config)
    assert set(result.bodies) == {"upper", "booster"}
    upper, booster = result.summary("upper"), result.summary("booster")
    assert upper["apogee_m"] > booster["apogee_m"] + 1000.0
    for body in result.bodies.values():
        landed = body.event("landed")
        assert landed is not None and abs(landed.position[2]) < 1e-6
    sep = next(ev for ev in result.events if ev.name == "separation" and ev.body == "upper")
    assert sep.t == pytest.approx(config.stages.separation_time, abs=1e-9)
    ignition = result.bodies["upper"].event("ignition")
    assert ignition.t == pytest.approx(config.stages.separation_time + config.stages.upper_ignition_delay, abs=1e-9)
    # Momentum is handed over at separation: both bodies start with the stack's velocity.
    b_start = result.bodies["booster"].segments[0].outputs[0, 4:7]
    np.testing.assert_allclose(b_start, sep.velocity, rtol=1e-9)


def test_a_rocket_without_a_tower_lifts_off_the_pad_and_flies(paper):
    # No tower: the pad holds the rocket until thrust exceeds weight, then it flies free. In still air a
    # vertical rocket flies the same path whether a tower guided it or not.
    from dataclasses import replace

    from rocket_sim.core.rocket import LaunchTower
    bare = fly(replace(paper, tower=LaunchTower(length=0.0))).bodies["rocket"]
    guided = fly(paper).summary()
    s = fly(replace(paper, tower=LaunchTower(length=0.0))).summary()
    assert bare.segments[0].phase in ("pad", "powered")  # the pad phase is one instant when thrust lifts at once
    assert bare.event("liftoff") is not None and bare.event("tower_clear") is None
    assert s["apogee_m"] == pytest.approx(guided["apogee_m"], rel=1e-3)
    assert s["flight_time_s"] == pytest.approx(guided["flight_time_s"], rel=1e-3)
    # Before liftoff the rocket stays on the pad: no position below it at any time.
    h, _ = bare.history()
    assert h[:, 3].min() >= -1e-9


@pytest.mark.parametrize("law", ["constant", "inverse_square"])
def test_gravity_law_of_the_description_in_vacuum(law, tmp_path):
    """launch.gravity: after burnout a vertical coast in vacuum rises v^2 / (2 g) with g held at the
    pad's value, and, with the paper's inverse square law, to where the energy per mass
    v^2 / 2 = G M (1 / r_b - 1 / r_top) is spent."""
    import yaml
    from conftest import vacuum

    from rocket_sim.core.constants import G_UNIVERSAL, M_EARTH, R_EARTH, gravity
    paper = ROCKETS / "paper_l730.yaml"
    data = yaml.safe_load(paper.read_text())
    data["motor"]["file"] = str((paper.parent / data["motor"]["file"]).resolve())
    data["launch"]["gravity"] = law
    path = tmp_path / "r.yaml"
    path.write_text(yaml.safe_dump(data))
    config = load_rocket(path)
    result = fly(config, vacuum())
    body = result.bodies["rocket"]
    burnout, apogee = body.event("burnout"), body.event("apogee")
    v, z = burnout.velocity[2], burnout.position[2]
    if law == "constant":
        expected = z + v**2 / (2 * gravity(0.0))
    else:
        mu = G_UNIVERSAL * M_EARTH
        expected = 1 / (1 / (R_EARTH + z) - v**2 / (2 * mu)) - R_EARTH
    assert apogee.position[2] == pytest.approx(expected, rel=1e-7)


def test_an_air_start_falls_as_the_closed_form_in_vacuum(tmp_path):
    """launch.initial: released at 1000 m moving east at 30 m/s, nose down, after its motor has
    burnt (t = 10 s), in vacuum with constant g: it lands sqrt(2 h / g) later, 30 m/s times that east."""
    import yaml
    from conftest import vacuum

    from rocket_sim.core.constants import gravity
    from rocket_sim.stochastic import montecarlo as mc
    from rocket_sim.stochastic.sampling import parse_sigmas
    from rocket_sim.stochastic.sinks import MemorySink
    paper = ROCKETS / "paper_l730.yaml"
    data = yaml.safe_load(paper.read_text())
    data["motor"]["file"] = str((paper.parent / data["motor"]["file"]).resolve())
    data["launch"] = {"gravity": "constant", "initial": {"time": 10.0, "position": [0.0, 0.0, 1000.0],
                                                         "velocity": [30.0, 0.0, 0.0], "elevation_deg": -90.0,
                                                         "body_rates": [0.0, 0.0, 2.0]}}
    path = tmp_path / "drop.yaml"
    path.write_text(yaml.safe_dump(data))
    config = load_rocket(path)
    landed = fly(config, vacuum()).bodies["rocket"].event("landed")
    fall = math.sqrt(2 * 1000.0 / gravity(0.0))
    assert landed.t == pytest.approx(10.0 + fall, rel=1e-6)
    assert landed.position[:2] == pytest.approx([30.0 * fall, 0.0], abs=1e-3)
    # The Monte Carlo flies the same air start, each flight's momenta from its own sampled mass: a run's
    # flights land where each flown alone does.
    spec = mc.MonteCarloSpec(config, 6, 3, parse_sigmas([]))
    flights = mc.run(spec, MemorySink(), workers=1).sink.arrays()
    for k in (0, 4):
        alone = mc.rerun(spec, k).summary()
        assert [flights["landing_east_m"][k], flights["landing_north_m"][k]] == pytest.approx(
            [alone["landing_east_m"], alone["landing_north_m"]], abs=1e-6)
    assert np.all(flights["status"] == 0) and np.ptp(flights["landing_east_m"]) > 0  # the noise moves them
    data["launch"]["tower"] = {"length": 3.0}
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(InputError, match="launch.initial: give either 'tower'"):
        load_rocket(path)


def _with_chutes(config, *chutes):
    return replace(config, rocket=replace(config.rocket, recovery=Recovery(tuple(chutes))))


def test_a_parachute_opened_by_time_on_the_way_up_stops_the_climb_as_drag_does(paper):
    """Opened 10 s into the climb (vertical tower, still air): the climb above the opening is that of a
    point mass under quadratic drag, h = m / (2k) ln(1 + k v0^2 / (m g)), k = rho C_D A / 2."""
    chute = Parachute("early", 1.4, 1.17, deploy_time=10.0)
    body = fly(_with_chutes(paper, chute)).bodies["rocket"]
    opened, apogee = body.event("early"), body.event("apogee")
    assert opened.t == pytest.approx(10.0, abs=1e-9)
    seg = next(s for s in body.segments if s.phase == "early")
    mass = seg.model.mass
    v0 = seg.solution.y[0, 5] / mass
    assert v0 > 50.0  # still climbing fast when it opens
    rho, g = Atmosphere(0.0)(opened.position[2])[0], 9.80665 * (6371008.8 / (6371008.8 + opened.position[2])) ** 2
    k = 0.5 * rho * 1.4 * 1.17
    assert apogee.position[2] - opened.position[2] == pytest.approx(mass / (2 * k) * math.log(1 + k * v0**2 / (mass * g)),
                                                                    rel=0.01)
    assert apogee.t > opened.t


def test_ejection_delay_after_burnout_previous_and_failure(paper):
    burnout = paper.rocket.burnout_time
    drogue = Parachute("drogue", 1.0, 0.1, after_burnout=6.0, delay=0.5)
    main = Parachute("main", 1.4, 1.17, delay=20.0)  # deploy: previous, 20 s after the drogue
    config = _with_chutes(paper, drogue, main)
    body = fly(config).bodies["rocket"]
    assert body.event("drogue").t == pytest.approx(burnout + 6.5, abs=1e-9)
    assert body.event("main").t == pytest.approx(burnout + 26.5, abs=1e-9)  # counted from the opening
    assert body.event("apogee").t > body.event("drogue").t
    # A failed deployment leaves the rocket ballistic: it climbs as with no parachute at all and opens none.
    failed = fly(config, failed=True).summary()
    bare = fly(_with_chutes(paper)).summary()
    assert failed["apogee_m"] == pytest.approx(bare["apogee_m"], rel=1e-6)
    assert not any(ev.name in ("drogue", "main") for ev in fly(config, failed=True).bodies["rocket"].events)


def test_a_time_trigger_after_apogee_opens_on_the_way_down(paper):
    t_apogee = fly(paper).summary()["time_to_apogee_s"]
    body = fly(_with_chutes(paper, Parachute("late", 1.4, 1.17, deploy_time=t_apogee + 5.0))).bodies["rocket"]
    late = body.event("late")
    assert late.t == pytest.approx(t_apogee + 5.0, abs=1e-9)
    assert body.event("apogee").t == pytest.approx(t_apogee, rel=1e-6)
    assert late.position[2] < body.event("apogee").position[2]


def _dropped(latitude, **launch):
    """The paper rocket released at rest 1000 m up, nose down, its motor burnt out (t = 10 s)."""
    paper = _with_chutes(load_rocket(ROCKETS / "paper_l730.yaml"))
    initial = InitialState(time=10.0, position=(0.0, 0.0, 1000.0), elevation=-math.pi / 2)
    return replace(paper, initial=initial, site=LaunchSite(latitude=latitude), **launch)


@pytest.mark.parametrize("latitude", [0.0, 60.0])
def test_a_body_dropped_in_the_turning_frame_lands_east_as_the_closed_form(latitude):
    """In vacuum with constant gravity, the pad's frame turning with the Earth: the centrifugal force
    lightens the fall (g' = g - w^2 R cos^2 phi) and pushes it towards the equator by
    w^2 R sin phi cos phi t^2 / 2; Coriolis turns it east by w g' t^3 cos phi / 3 (first order in w)."""
    from conftest import vacuum

    from rocket_sim.core.constants import EARTH_ROTATION_RATE as w
    from rocket_sim.core.constants import R_EARTH, gravity
    config = _dropped(latitude, earth_rotation=True, gravity="constant")
    landed = fly(config, vacuum()).bodies["rocket"].event("landed")
    phi, g, radius = math.radians(latitude), gravity(0.0), R_EARTH
    g_vertical = g - w**2 * radius * math.cos(phi) ** 2
    fall = math.sqrt(2 * 1000.0 / g_vertical)
    assert landed.t - 10.0 == pytest.approx(fall, rel=2e-5)
    assert landed.position[0] == pytest.approx(w * g_vertical * fall**3 * math.cos(phi) / 3, rel=0.01)
    assert landed.position[1] == pytest.approx(-w**2 * radius * math.sin(phi) * math.cos(phi) * fall**2 / 2,
                                               rel=0.01, abs=1e-6)
    still = fly(replace(config, earth_rotation=False), vacuum()).bodies["rocket"].event("landed")
    assert still.position[:2] == pytest.approx([0.0, 0.0], abs=1e-9)


def test_wgs84_gravity_with_the_earths_rotation_is_the_normal_gravity_on_the_pad():
    """WGS-84 normal gravity (published): 9.7803253359 m/s^2 at the equator, 9.8321849378 at the poles;
    what an accelerometer at rest on the pad reads with J2 gravitation and the frame's centrifugal force."""
    from conftest import vacuum

    from rocket_sim.core.constants import J2Gravity
    from rocket_sim.core.rocket_model import OMEGA_X, R_CENTRE, RocketModel
    assert J2Gravity(90.0)(0.0) == pytest.approx(9.8321849378, rel=2e-5)
    paper = load_rocket(ROCKETS / "paper_l730.yaml")
    for latitude, normal in ((0.0, 9.7803253359), (90.0, 9.8321849378)):
        config = replace(paper, site=LaunchSite(latitude=latitude), gravity="wgs84_j2", earth_rotation=True)
        model = RocketModel(config.rocket, vacuum().air(J2Gravity(latitude)), rail=config.tower)
        model.cfg[OMEGA_X:OMEGA_X + 3] = config.frame_rotation()
        model.cfg[R_CENTRE] = 6378137.0 * (1 - (1 / 298.257223563) * math.sin(math.radians(latitude)) ** 2)
        y = model.state(np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0]), np.zeros(3), np.zeros(3), t=-1.0)
        assert model.accelerometer(-1.0, y)[2] == pytest.approx(normal, rel=5e-5)  # before ignition


def test_a_parachute_inflates_over_its_lag_as_an_independent_integration_says():
    """A drogue then a main opening over 2 s, in uniform still air: the descent against scipy's
    solve_ivp of m dv/dt = -m g + rho v^2 C_D A(t) / 2 with C_D A rising linearly from the drogue's."""
    from conftest import uniform_air
    from scipy.integrate import solve_ivp

    from rocket_sim.core.constants import gravity
    drogue = Parachute("drogue", 1.0, 0.1)
    main = Parachute("main", 1.4, 1.2, deploy_altitude=1500.0, inflation=2.0, body_cda=0.05)
    paper = load_rocket(ROCKETS / "paper_l730.yaml")
    config = replace(_with_chutes(paper, drogue, main), gravity="constant")
    body = fly(config, uniform_air(density=1.1)).bodies["rocket"]
    seg = next(s for s in body.segments if s.phase == "main")
    mass, t0 = seg.model.mass, body.event("main").t
    v0 = seg.solution.y[0, 5] / mass

    def fall(t, v):
        # From the drogue's and the hanging airframe's to the main's and the airframe's given below it.
        before = 0.1 + hanging_drag_area(paper.rocket.geometry.a_rb)
        cda = before + (1.68 + 0.05 - before) * min((t - t0) / 2.0, 1.0)
        return [-gravity(0.0) + 0.5 * 1.1 * v[0] ** 2 * cda / mass]
    t = seg.solution.t[seg.solution.t < t0 + 6.0]
    reference = solve_ivp(fall, (t0, t[-1]), [v0], t_eval=t, rtol=1e-10, atol=1e-10, max_step=0.01)
    assert seg.solution.y[: t.size, 5] / mass == pytest.approx(reference.y[0], rel=1e-5)
    assert not math.isclose(v0, reference.y[0][-1], rel_tol=0.5)  # it did slow down


def test_the_airframe_under_a_canopy_adds_its_drag_area_to_the_canopys(paper):
    """Terminal descent in uniform still air, v = sqrt(2 m g / (rho (C_D A + body_cda))): the hanging
    airframe's computed drag area (0.82 A_ref, Hoerner) by default, the description's where given."""
    from conftest import uniform_air

    from rocket_sim.core.constants import gravity
    config = replace(paper, gravity="constant")
    for body_cda, expected in ((None, 0.82 * paper.rocket.geometry.a_rb), (0.3, 0.3), (0.0, 0.0)):
        body = fly(_with_chutes(config, Parachute("drogue", 1.0, 0.2, body_cda=body_cda)),
                   uniform_air(density=1.1)).bodies["rocket"]
        seg = next(s for s in body.segments if s.phase == "drogue")
        mass = seg.model.mass
        rate = -seg.solution.y[-1, 5] / mass
        assert rate == pytest.approx(math.sqrt(2 * mass * gravity(0.0) / (1.1 * (0.2 + expected))), rel=1e-4)


def test_a_descent_rate_trigger_opens_when_the_fall_reaches_the_rate(paper):
    chute = Parachute("backup", 1.4, 1.17, descent_rate=40.0)
    body = fly(_with_chutes(paper, chute)).bodies["rocket"]
    opened = body.event("backup")
    assert -opened.velocity[2] == pytest.approx(40.0, rel=1e-6)
    assert opened.t > body.event("apogee").t


def test_air_brakes_open_from_burnout_fly_as_the_same_drag_in_the_coasting_coefficient(paper):
    """A device of drag area C_D A open from burnout to apogee is the coasting axial coefficient plus
    C_D A / A_ref (in still air, flying straight up, alpha = 0, where C_A's cos(alpha) is 1); both
    integrated tightly, so that the two formulations' own step sequences do not differ by the tolerance."""
    from rocket_sim.core.rocket import DragDevice
    from rocket_sim.core.tables import Table
    paper = replace(paper, integration=replace(paper.integration, rtol=1e-10, atol=1e-10))
    rocket = paper.rocket
    cda = 0.004
    braked = replace(paper, rocket=replace(rocket, drag_devices=(DragDevice("brakes", cda),)))
    off = rocket.aero.c_a_power_off
    shifted = Table(dict(zip(off.axis_names, off.grids)), np.asarray(off.values) + cda / rocket.geometry.a_rb)
    draggier = replace(paper, rocket=replace(rocket, aero=replace(rocket.aero, c_a_power_off=shifted)))
    a, b = fly(braked).summary(), fly(draggier).summary()
    assert a["apogee_m"] == pytest.approx(b["apogee_m"], rel=1e-8)  # 27 um: the tolerance, accumulated
    assert a["time_to_apogee_s"] == pytest.approx(b["time_to_apogee_s"], rel=1e-8)
    assert a["apogee_m"] < fly(paper).summary()["apogee_m"] - 100.0


def test_air_brakes_open_and_close_on_their_schedule(paper):
    from rocket_sim.core.rocket import DragDevice
    burnout = paper.rocket.burnout_time
    brakes = DragDevice("brakes", 0.004, open_after_burnout=1.0, close_time=15.0)
    body = fly(replace(paper, rocket=replace(paper.rocket, drag_devices=(brakes,)))).bodies["rocket"]
    assert body.event("brakes_open").t == pytest.approx(burnout + 1.0, abs=1e-9)
    assert body.event("brakes_close").t == pytest.approx(15.0, abs=1e-9)
    always = fly(replace(paper, rocket=replace(paper.rocket, drag_devices=(DragDevice("brakes", 0.004),))))
    apogee = body.event("apogee").position[2]
    assert always.summary()["apogee_m"] < apogee < fly(paper).summary()["apogee_m"]
