"""Bad input gives one clear error naming the file, the key and the problem."""
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from rocket_sim.core.rocket import LaunchSite
from rocket_sim.io.config import load_rocket
from rocket_sim.io.eng import load_motor
from rocket_sim.io.errors import InputError, InputWarning
from rocket_sim.io.logs.columns import load_column_map
from rocket_sim.io.profile import load_atmosphere, load_forecast, load_profile
from rocket_sim.ros import launch as launch_file

DATA = Path(__file__).resolve().parent.parent / "rocket_sim" / "data"
PAPER = DATA / "rockets" / "paper_l730.yaml"


@pytest.fixture
def rocket_dir(tmp_path):
    (tmp_path / "rockets").mkdir()
    shutil.copytree(DATA / "motors", tmp_path / "motors")
    return tmp_path / "rockets"


def write(rocket_dir, data, name="r.yaml"):
    path = rocket_dir / name
    path.write_text(yaml.safe_dump(data) if not isinstance(data, str) else data)
    return path


def paper_data():
    return yaml.safe_load(PAPER.read_text())


def edited(change):
    data = paper_data()
    change(data)
    return data


CASES = [
    ("unknown top-level key", lambda d: d.update(colour="red"), "colour: unknown key"),
    ("unknown nested key", lambda d: d["geometry"].update(lenght=2.6), "geometry.lenght: unknown key"),
    ("missing required", lambda d: d["geometry"].pop("x_rb"), "geometry.x_rb: required key is missing"),
    ("missing section", lambda d: d.pop("aerodynamics"), "aerodynamics: required key is missing"),
    ("negative mass", lambda d: d["mass"]["dry"].update(mass=-3.0), "mass.dry.mass: must be positive, got -3"),
    ("negative inertia", lambda d: d["mass"]["dry"].update(i_xx=-1.0), "mass.dry.i_xx: must be positive"),
    ("non-monotonic axis", lambda d: d["aerodynamics"]["c_a"].update(mach=[0, 0.6, 0.5, 0.9, 1.0, 1.1, 1.2, 1.5, 2]),
     "aerodynamics.c_a: axis 'mach' must be strictly increasing"),
    ("NaN axis", lambda d: d["aerodynamics"]["c_a"]["mach"].__setitem__(3, float("nan")),
     "aerodynamics.c_a: axis 'mach' contains NaN"),
    ("NaN value", lambda d: d["aerodynamics"]["c_a"]["values"].__setitem__(3, float("nan")),
     "aerodynamics.c_a: values contain NaN"),
    ("wrong table length", lambda d: d["aerodynamics"]["c_a"]["values"].pop(),
     "aerodynamics.c_a: values have shape (8,), the axes ('mach',) need (9,)"),
    ("not a number", lambda d: d["geometry"].update(diameter="wide"), "geometry.diameter: expected a number, got 'wide'"),
    ("bad deploy", lambda d: d["recovery"]["parachutes"][1].update(deploy="soon"),
     "recovery.parachutes[1].deploy: expected apogee, previous (the delay after the previous parachute), "
     "{altitude: m}, {time: s}, {after_burnout: s} or {descent_rate: m/s}, got 'soon'"),
    ("two triggers", lambda d: d["recovery"]["parachutes"][1].update(deploy={"altitude": 300, "time": 5}),
     "recovery.parachutes[1].deploy: expected apogee, previous"),
    ("negative time", lambda d: d["recovery"]["parachutes"][1].update(deploy={"after_burnout": -1}),
     "recovery.parachutes[1].deploy.after_burnout: must be at least 0, got -1"),
    ("negative inflation", lambda d: d["recovery"]["parachutes"][1].update(inflation=-2),
     "recovery.parachutes[1].inflation: must be at least 0, got -2"),
    ("earth rotation", lambda d: d["launch"].update(earth_rotation="yes"),
     "launch.earth_rotation: expected true or false, got 'yes'"),
    ("brakes without area", lambda d: d.update(drag_devices=[{"name": "brakes", "c_d": 1.2, "open": {"time": 5}}]),
     "drag_devices[0].area: required key is missing"),
    ("brakes two triggers", lambda d: d.update(drag_devices=[{"c_d": 1.2, "area": 0.01,
                                                              "open": {"time": 5, "after_burnout": 1}}]),
     "drag_devices[0].open: expected {time: s} or {after_burnout: s}"),
    ("brakes close first", lambda d: d.update(drag_devices=[{"c_d": 1.2, "area": 0.01, "open": {"time": 9},
                                                             "close": {"time": 5}}]),
     "drag_devices[0].close: closes at 5 s, before it opens at 9 s"),
    ("brakes commanded and timed", lambda d: d.update(drag_devices=[{"c_d": 1.2, "area": 0.01, "open": {"time": 5},
                                                                     "commanded": {"rate": 2.0}}]),
     "drag_devices[0].commanded: a commanded device has no open or close of its own"),
    ("brakes actuator rate", lambda d: d.update(drag_devices=[{"c_d": 1.2, "area": 0.01, "commanded": {"rate": 0}}]),
     "drag_devices[0].commanded.rate: must be positive, got 0"),
    ("gravity law", lambda d: d["launch"].update(gravity="moon"),
     "launch.gravity: expected one of inverse_square, constant, wgs84_j2, got 'moon'"),
    ("probability", lambda d: d["recovery"].update(failure_probability=1.5),
     "recovery.failure_probability: must be between 0 and 1"),
    ("motor file missing", lambda d: d["motor"].update(file="../motors/nope.eng"), "nope.eng: cannot read motor file"),
    ("motor position", lambda d: d["motor"].pop("position"), "motor.position: required key is missing"),
    ("scenario", lambda d: d.update(scenario="orbit"), "scenario: unknown scenario 'orbit'"),
    ("tower", lambda d: d["launch"]["tower"].update(elevation_deg=120), "launch.tower.elevation_deg: must be in (0, 90]"),
]


@pytest.mark.parametrize("label, change, message", CASES, ids=[c[0] for c in CASES])
def test_rocket_description_errors_name_file_key_and_problem(rocket_dir, label, change, message):
    path = write(rocket_dir, edited(change))
    with pytest.raises(InputError) as err:
        load_rocket(path)
    text = str(err.value)
    assert message in text
    assert str(path) in text or "nope.eng" in text
    assert "\n" not in text


def test_malformed_yaml_names_the_line(rocket_dir):
    path = write(rocket_dir, "name: x\ngeometry: {x_rb: 2.6\nmass: 3\n")
    with pytest.raises(InputError, match=r"r\.yaml: line \d+: malformed YAML"):
        load_rocket(path)


@pytest.mark.parametrize("what, load", [
    ("rocket description", load_rocket),
    ("launch file", lambda path: launch_file.parse(path, {})),
    ("column map", load_column_map),
    (None, lambda path: load_atmosphere(path, LaunchSite())),  # a YAML wind profile
])
def test_every_yaml_input_names_the_file_and_line(tmp_path, what, load):
    path = tmp_path / "in.yaml"
    path.write_text("a: 1\nb: {c: 2\nd: 3\n")
    with pytest.raises(InputError, match=r"in\.yaml: line 3: malformed YAML \(.*expected ','"):
        load(path)
    if what:
        with pytest.raises(InputError, match=f"absent.yaml: cannot read {what} \\(No such file or directory\\)"):
            load(tmp_path / "absent.yaml")


def test_parachute_triggers_read_from_the_description(rocket_dir):
    data = paper_data()
    data["recovery"]["parachutes"] = [
        {"name": "drogue", "c_d": 1.0, "area": 0.1, "deploy": {"after_burnout": 6.0}},
        {"name": "main", "c_d": 1.4, "area": 1.2, "deploy": "previous", "delay": 10.0},
        {"name": "spare", "c_d": 1.4, "area": 1.2, "deploy": {"time": 90.0}}]
    drogue, main, spare = load_rocket(write(rocket_dir, data)).rocket.recovery.parachutes
    assert (drogue.after_burnout, drogue.trigger_time(3.0), main.at_apogee, main.delay) == (6.0, 9.0, True, 10.0)
    assert (spare.deploy_time, spare.trigger_time(3.0), spare.at_apogee) == (90.0, 90.0, False)


def test_a_parachutes_body_cda_is_read_and_checked(rocket_dir):
    data = paper_data()
    data["recovery"]["parachutes"] = [{"name": "drogue", "c_d": 1.0, "area": 0.1, "body_cda": 0.02},
                                      {"name": "main", "c_d": 1.4, "area": 1.2, "deploy": {"altitude": 300.0}}]
    drogue, main = load_rocket(write(rocket_dir, data)).rocket.recovery.parachutes
    assert (drogue.body_cda, main.body_cda) == (0.02, None)
    data["recovery"]["parachutes"][0]["body_cda"] = -0.1
    with pytest.raises(InputError, match=r"recovery.parachutes\[0\].body_cda: must be at least 0, got -0.1"):
        load_rocket(write(rocket_dir, data))


def test_a_motor_table_inline_or_from_a_csv_file(rocket_dir):
    data = paper_data()
    table = {"t": [0.0, 3.0], "thrust": [900.0, 900.0], "mass": [4.0, 2.5], "x_cm": [0.3, 0.5],
             "i_xx": [0.1, 0.06], "i_zz": [0.003, 0.002]}
    data["motor"] = {"table": table, "length": 0.9, "diameter": 0.075, "position": 1.7}
    rocket = load_rocket(write(rocket_dir, data)).rocket
    (mass, *_), rates = rocket.mass_properties(1.5)
    assert mass == pytest.approx(3.68 + 3.25) and rates[0] == pytest.approx(-0.5)
    (rocket_dir / "tank.csv").write_text("t,thrust,mass,x_cm,i_xx,i_zz\n0,900,4,0.3,0.1,0.003\n3,900,2.5,0.5,0.06,0.002\n")
    data["motor"]["table"] = "tank.csv"
    assert load_rocket(write(rocket_dir, data)).rocket.mass_properties(1.5)[0][0] == pytest.approx(mass)
    data["motor"]["table"] = dict(table, x_cm=[0.3, 1.2])
    with pytest.raises(InputError, match=r"motor.table: motor motor: x_cm must be on the motor \(0 to its length 0.9 m\)"):
        load_rocket(write(rocket_dir, data))


def test_mass_table_and_jet_damping(rocket_dir):
    data = paper_data()
    data["mass"] = {"table": {"t": [0, 1, 2], "mass": [6, 5, 4], "x_cm": [1.7, 1.6, 1.5], "i_xx": [3, 2.8, 2.6],
                              "i_zz": [0.01, 0.01, 0.01]}}
    config = load_rocket(write(rocket_dir, data))
    (mass, x_cm, i_xx, i_yy, _, c_da), rates = config.rocket.mass_properties(0.5)
    assert (mass, x_cm, i_yy) == pytest.approx((5.5, 1.65, 2.9))
    # Jet damping from the table's own mass flow, nozzle at the motor's aft end (1.951 + 0.649 m).
    assert c_da == pytest.approx(0.5 * (0.81 + 1.0))
    assert config.rocket.mass_properties(1.0)[0][5] == pytest.approx(1.0 * (2.6 - 1.6) ** 2)
    data["mass"]["table"]["i_zz"] = [0.01, -0.01, 0.01]
    with pytest.raises(InputError, match="mass.table.i_zz: must be positive"):
        load_rocket(write(rocket_dir, data))


def test_thrust_table_motor_equals_the_eng_file(rocket_dir):
    motor = load_motor(DATA / "motors" / "Cesaroni_2765L730-P.eng")
    data = paper_data()
    data["motor"] = {"thrust": {"t": motor.time.tolist(), "values": motor.thrust.tolist()}, "position": 1.951,
                     "propellant_mass": 1.351, "total_mass": 2.247, "length": 0.649, "diameter": 0.054}
    from_table = load_rocket(write(rocket_dir, data)).rocket
    from_file = load_rocket(PAPER).rocket
    for t in (0.0, 0.3, 1.7, 3.5, 5.0):
        assert from_table.thrust(t) == from_file.thrust(t)
        assert from_table.mass_properties(t)[0] == pytest.approx(from_file.mass_properties(t)[0], rel=1e-12)
    data["motor"]["thrust"]["values"][3] = -5.0
    with pytest.raises(InputError, match="motor.thrust: motor motor: thrust must not be negative"):
        load_rocket(write(rocket_dir, data))
    data["motor"]["file"] = "x.eng"
    with pytest.raises(InputError, match="motor.file: give exactly one of 'file'"):
        load_rocket(write(rocket_dir, data))


@pytest.mark.parametrize("text, message", [
    ("L730 54 649 0 1.351\n0 10\n1 0\n", "line 1: the header needs 7 fields"),
    ("L730 54 649 0 1.351 2.247 CTI\n0 10\n0.5 abc\n", "line 3: expected 'time thrust', got '0.5 abc'"),
    ("L730 54 649 0 1.351 2.247 CTI\n0 10\n", "needs at least two thrust points"),
    ("L730 54 649 0 3.0 2.247 CTI\n0 10\n1 0\n", "propellant mass 3.0 kg must be between 0 and the total"),
    ("L730 54 649 0 1.351 2.247 CTI\n0 10\n1 5\n0.5 0\n", "times must start at or after 0 and never decrease"),
    ("; only comments\n", "needs at least two thrust points, found 0"),
    ("0 10\n1 0\n", "the file gives no propellant_mass, total_mass, length, diameter: give motor.propellant_mass"),
])
def test_malformed_eng_file(tmp_path, text, message):
    path = tmp_path / "bad.eng"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        load_motor(path)
    assert message in str(err.value) and "bad.eng" in str(err.value)


def test_the_real_l730_file_parses():
    motor = load_motor(DATA / "motors" / "Cesaroni_2765L730-P.eng")
    # SOURCE.md: 54 mm x 649 mm, propellant 1.351 kg, total 2.247 kg, about 2764 N s over 3.77 s.
    assert (motor.diameter, motor.length, motor.propellant_mass, motor.total_mass) == (0.054, 0.649, 1.351, 2.247)
    assert motor.total_impulse == pytest.approx(2764, rel=0.005)
    assert motor.burn_time == pytest.approx(3.77, abs=0.01)


L730_RSE = """<engine-database><engine-list>
<engine code="L730" mfg="Cesaroni" dia="54." len="649." initWt="2247." propWt="1351.">
<data>{samples}</data></engine></engine-list></engine-database>"""


def test_motor_files_as_people_have_them_give_the_same_motor(rocket_dir):
    """RockSim .rse (grams, mm), a headerless .eng and a time,thrust CSV with the masses and sizes in
    the description: the same motor as the RASP file, whose values they carry."""
    reference = load_motor(DATA / "motors" / "Cesaroni_2765L730-P.eng")
    samples = list(zip(reference.time.tolist(), reference.thrust.tolist()))
    rse = rocket_dir / "l730.rse"
    rse.write_text(L730_RSE.format(samples="".join(f'<eng-data t="{t}" f="{f}" m="0" cg="0"/>' for t, f in samples)))
    bare = rocket_dir / "l730_bare.eng"
    bare.write_text("".join(f"{t} {f}\n" for t, f in samples))
    table = rocket_dir / "l730.csv"
    table.write_text("time,thrust\n" + "".join(f"{t},{f}\n" for t, f in samples))
    sizes = {"propellant_mass": 1.351, "total_mass": 2.247, "length": 0.649, "diameter": 0.054}
    reference_rocket = load_rocket(PAPER).rocket
    for name, extra in (("l730.rse", {}), ("l730_bare.eng", sizes), ("l730.csv", sizes)):
        data = paper_data()
        data["motor"] = {"file": name, "position": 1.951, **extra}
        rocket = load_rocket(write(rocket_dir, data)).rocket
        for t in (0.0, 0.3, 1.7, 3.5, 5.0):
            np.testing.assert_allclose(np.concatenate(rocket.thrust(t)), np.concatenate(reference_rocket.thrust(t)),
                                       rtol=1e-12, err_msg=name)
            assert rocket.mass_properties(t)[0] == pytest.approx(reference_rocket.mass_properties(t)[0], rel=1e-12)
    data = paper_data()
    data["motor"] = {"file": "l730_bare.eng", "position": 1.951}
    with pytest.raises(InputError, match="l730_bare.eng: the file gives no propellant_mass, total_mass, length, "
                                         "diameter: give motor.propellant_mass"):
        load_rocket(write(rocket_dir, data))
    # The description's values replace the file's.
    data["motor"] = {"file": "../motors/Cesaroni_2765L730-P.eng", "position": 1.951, "total_mass": 2.5}
    assert load_rocket(write(rocket_dir, data)).rocket.mass_properties(0.0)[0][0] == pytest.approx(
        reference_rocket.mass_properties(0.0)[0][0] + 0.253)


def test_a_mass_table_from_a_csv_file_equals_the_same_table_inline(rocket_dir):
    t, mass, x_cm = [0.0, 2.0, 4.0], [6.0, 5.2, 4.6], [1.5, 1.45, 1.4]
    inertia, roll = [2.5, 2.3, 2.2], [0.01, 0.009, 0.008]
    data = paper_data()
    data["mass"] = {"table": {"t": t, "mass": mass, "x_cm": x_cm, "i_xx": inertia, "i_zz": roll}}
    inline = load_rocket(write(rocket_dir, data)).rocket
    (rocket_dir / "mass.csv").write_text("t,mass,x_cm,i_xx,i_zz\n" + "".join(
        f"{a},{b},{c},{d},{e}\n" for a, b, c, d, e in zip(t, mass, x_cm, inertia, roll)))
    data["mass"] = {"table": "mass.csv"}
    from_csv = load_rocket(write(rocket_dir, data)).rocket
    for time in (0.0, 1.0, 3.9):
        assert from_csv.mass_properties(time)[0] == pytest.approx(inline.mass_properties(time)[0], rel=1e-15)
    (rocket_dir / "mass.csv").write_text("t,mass,x_cm,i_xx,i_zz,wet\n0,6,1.5,2.5,0.01,1\n1,5,1.5,2.4,0.01,1\n")
    with pytest.raises(InputError, match="mass.csv: wet: unknown key"):
        load_rocket(write(rocket_dir, data))


def test_rail_buttons_must_be_on_the_rocket_and_the_rail_must_guide_it(rocket_dir):
    data = paper_data()
    data["launch"]["tower"]["buttons"] = [1.2, 2.7]
    with pytest.raises(InputError, match="launch.tower.buttons: a button at 2.7 m is not on the 2.6 m rocket"):
        load_rocket(write(rocket_dir, data))
    data["launch"]["tower"] = {"length": 1.0, "buttons": [1.0, 1.4]}
    with pytest.raises(InputError, match="the last button is 1.2 m from the tail: more than the 1 m rail"):
        load_rocket(write(rocket_dir, data))
    data["launch"]["tower"] = {"length": 5.0, "buttons": [1.0, 2.1]}
    assert load_rocket(write(rocket_dir, data)).tower.guided(2.6) == pytest.approx(4.5)


def test_negative_thrust_from_a_load_cell_is_clipped_with_a_warning(tmp_path):
    from rocket_sim.io.errors import InputWarning
    path = tmp_path / "static_fire.eng"
    path.write_text("X100 38 150 0 0.1 0.3 test\n0 -0.4\n0.1 80\n1.0 60\n1.2 -0.2\n1.3 0\n")
    with pytest.warns(InputWarning, match="static_fire.eng: 2 negative thrust sample"):
        motor = load_motor(path)
    assert motor.thrust.min() == 0.0 and motor.total_impulse == pytest.approx(
        np.trapezoid(np.clip([-0.4, 80, 60, -0.2, 0], 0, None), [0, 0.1, 1.0, 1.2, 1.3]))


def test_drag_curves_without_a_header_or_out_of_order(tmp_path):
    from rocket_sim.io.drag_curve import load_drag_curve
    from rocket_sim.io.errors import InputWarning
    plain = tmp_path / "plain.csv"
    plain.write_text("0.0,0.5\n0.5,0.52\n0.9,0.7\n")
    on, off = load_drag_curve(plain)
    assert off is None and on({"mach": 0.7}) == pytest.approx(0.61)
    shuffled = tmp_path / "shuffled.csv"
    shuffled.write_text("mach,c_d\n0.9,0.7\n0.0,0.5\n0.5,0.50\n0.5,0.54\n")
    with pytest.warns(InputWarning, match="shuffled.csv: mach: Mach numbers out of order, sorted; 1 repeated"):
        on, _ = load_drag_curve(shuffled)
    assert on({"mach": 0.5}) == pytest.approx(0.52) and on({"mach": 0.9}) == pytest.approx(0.7)


@pytest.mark.parametrize("text, message", [
    ("altitude,wind_east\n0,1\n", "wind_east: missing column: give wind_east and wind_north"),
    ("altitude,wind_east,wind_north\n0,1,2\n100,nan,2\n", "wind_east: contains NaN"),
    ("altitude,wind_east,wind_north\n0,1,2\n100,1\n", "row 3: has 2 fields, the header has 3"),
    ("altitude,wind_east,wind_north\n0,1,2\n0,1,2\n", "profile altitude must be strictly increasing"),
    ("altitude,wind_east,wind_north,humidity\n0,1,2,3\n", "humidity: unknown column"),
])
def test_bad_profiles(tmp_path, text, message):
    path = tmp_path / "wind.csv"
    path.write_text(text)
    for load in (load_atmosphere, load_forecast):  # the Monte Carlo reads forecasts with load_forecast
        with pytest.raises(InputError) as err:
            load(path, LaunchSite(altitude=100.0))
        assert message in str(err.value) and "wind.csv" in str(err.value)


def test_a_profile_above_the_pad_is_held_down_to_the_ground_with_a_warning(tmp_path):
    from rocket_sim.io.errors import InputWarning
    path = tmp_path / "wind.csv"
    path.write_text("altitude,wind_east,wind_north,temperature\n500,3,-2,280\n900,5,1,278\n")
    with pytest.warns(InputWarning, match=r"wind.csv: altitude: the profile starts at 500.0 m MSL, 400.0 m above"):
        atmosphere = load_atmosphere(path, LaunchSite(altitude=100.0))
    standard = load_atmosphere(None, LaunchSite(altitude=100.0))
    ground = atmosphere(0.0)
    assert ground[3:5] == pytest.approx([3.0, -2.0])  # the lowest wind, held
    # The lowest level's deviation from the standard atmosphere (280 K at 500 m), held.
    t_std_500 = 288.15 - 0.0065 * 500
    assert ground[1] == pytest.approx(standard(0.0)[1] + 280 - t_std_500, abs=0.01)


def test_profile_forms_agree(tmp_path):
    csv_path = tmp_path / "w.csv"
    csv_path.write_text("height,wind_speed,wind_direction_deg\n0,10,270\n1000,20,180\n")
    yaml_path = tmp_path / "w.yaml"
    yaml_path.write_text("altitude: [100, 1100]\nwind_east: [10, 0]\nwind_north: [0, 20]\n")
    a, b = load_profile(csv_path, site_altitude=100.0), load_profile(yaml_path)
    # A westerly (from 270 deg) blows towards the east; a southerly (from 180 deg) towards the north.
    for name in ("altitude", "wind_east", "wind_north"):
        assert getattr(a, name) == pytest.approx(getattr(b, name), abs=1e-12)


def test_output_files_appear_only_when_complete(tmp_path):
    from rocket_sim.io.files import atomic_open, write_text
    path = tmp_path / "out.csv"
    write_text(path, "old\n")
    with pytest.raises(RuntimeError):
        with atomic_open(path) as fh:
            fh.write("half a fi")
            raise RuntimeError("interrupted")
    assert path.read_text() == "old\n" and not (tmp_path / "out.csv.part").exists()
    assert write_text(path, "new\n").read_text() == "new\n"


ROCKET = Path(__file__).resolve().parent.parent / "launch_configs" / "rockets" / "paper_l730.yaml"
BOMB = "".join(f"l{k}: &l{k} [{', '.join([f'*l{k - 1}'] * 9) if k else 'lol'}]\n" for k in range(9))


def _hostile_files(tmp):
    """Files a careless or hostile user hands the tools."""
    text = ROCKET.read_text().replace("../motors/", f"{ROCKET.parent.parent / 'motors'}/")
    (tmp / "bomb.yaml").write_text(text + BOMB.replace("l0: &l0 [lol]", "l0: &l0 [lol, lol]"))
    (tmp / "nonutf.yaml").write_bytes(b"name: \xff\xfe\n")
    (tmp / "duplicate.yaml").write_text(text + "name: again\n")
    (tmp / "tiny.yaml").write_text(text.replace("diameter: 0.076", "diameter: 1.0e-300"))
    (tmp / "huge.yaml").write_text(text.replace("diameter: 0.076", "diameter: 1.0e+300"))
    (tmp / "fins.yaml").write_text(text.replace("aerodynamics:", "aerodynamics:\n  n_fin_points: 100000000", 1))
    (tmp / "empty").mkdir()
    (tmp / "random.bin").write_bytes(np.random.default_rng(0).bytes(3000))
    (tmp / "file").write_text("x")
    (tmp / "loop").symlink_to(tmp / "loop")
    profiles = {"zero_pressure": ("height,wind_east,wind_north,pressure", "0,1,1,0.0", "5000,1,1,0.0"),
                "direction": ("height,wind_speed,wind_direction_deg", "0,5,400", "5000,5,400"),
                "cold": ("height,wind_east,wind_north,temperature", "0,1,1,-5", "5000,1,1,-5"),
                "gale": ("height,wind_speed,wind_direction_deg", "0,1e308,90", "5000,1e308,90")}
    for name, rows in profiles.items():
        (tmp / f"{name}.csv").write_text("\n".join(rows) + "\n")

HOSTILE = [
    (["fly", "/dev/zero"], "not a regular file"),
    (["fly", "--wind", "/dev/urandom"], "not a regular file"),
    (["log2bag", "/dev/zero", "-o", "{tmp}/b"], "not a regular file"),
    (["compare", "/dev/zero", "--sim", str(ROCKET)], "not a regular file"),
    (["fly", "{tmp}/bomb.yaml"], "expands to more than"),
    (["fly", "{tmp}/nonutf.yaml"], "not UTF-8 text"),
    (["fly", "{tmp}/duplicate.yaml"], "duplicate key 'name'"),
    (["fly", "{tmp}/tiny.yaml"], "diameter: is too small to be real"),
    (["fly", "{tmp}/huge.yaml"], "diameter: must be at most"),
    (["fly", "{tmp}/fins.yaml"], "n_fin_points"),
    (["fly", "--out", "{tmp}/file"], "--out names a file"),
    (["fly", "--out", "{tmp}/file/run"], "file/run: cannot make the output directory (Not a directory)"),
    (["fly", "--out", "{tmp}/loop"], "loop: cannot make the output directory (Too many levels of symbolic links)"),
    (["compare", "{tmp}/loop", "--sim", str(ROCKET)], "loop: cannot read log (Too many levels of symbolic links)"),
    (["compare", str(ROCKET.parent.parent.parent / "rocket_sim" / "data" / "flights" / "ndrt_2020" /
                     "raven_flight_data.csv"), "--sim", str(ROCKET), "--out", "{tmp}/loop"],
     "cannot make the output directory"),
    (["montecarlo", "-n", "3", "--out", "{tmp}/loop"], "cannot make the output directory"),
    (["montecarlo", "-n", "5", "--rtol", "0"], "--rtol"),
    (["montecarlo", "-n", "5", "--rtol", "1e-300"], "--rtol"),
    (["montecarlo", "-n", "5", "--seed", "-1"], "--seed"),
    (["montecarlo", "-n", "5", "--workers", "0"], "--workers"),
    (["montecarlo", "-n", "5", "--batch-size", "0"], "--batch-size"),
    (["montecarlo", "-n", "5", "--sweep", "c_a="], "--sweep"),
    (["montecarlo", "-n", "5", "--keep-out", "nan,0,5"], "--keep-out: every number must be finite"),
    (["montecarlo", "-n", "5", "--keep-out", "0,0,-5"], "with a positive radius"),
    (["montecarlo", "-n", "5", "--polygon=0,0;1,1"], "--polygon: needs at least three vertices"),
    (["montecarlo", "-n", "5", "--polygon=0,0;100,100;100,0;0,100"], "--polygon: edges 1 and 3 cross"),
    (["montecarlo", "-n", "5", "--polygon=nan,0;1,1;1,0"], "--polygon: every number must be finite"),
    (["montecarlo", "-n", "5", "--polygon="], "--polygon: expected groups of 2"),
    (["montecarlo", "-n", "5", "--uncertainty", "{tmp}/missing.json"], "missing.json: cannot read uncertainty file"),
    (["calibrate", "{tmp}/missing.yaml", "-o", "{tmp}/u.json"], "missing.yaml: cannot read fleet"),
    (["wind", "learn", "{tmp}/missing.yaml", "-o", "{tmp}/w.json"], "missing.yaml: cannot read fleet"),
    (["compare", "{tmp}/empty", "--sim", str(ROCKET)], "not a bag"),
    (["compare", "{tmp}/random.bin", "--sim", str(ROCKET)], "unrecognised log format"),
    (["bag", "reindex", "{tmp}/empty"], "no .mcap file"),
    (["fly", "--wind", "{tmp}/zero_pressure.csv"], "pressure: value 0 (row 1) is outside"),
    (["fly", "--wind", "{tmp}/direction.csv"], "wind_direction_deg: value 400"),
    (["fly", "--wind", "{tmp}/cold.csv"], "temperature: value -5"),
    (["fly", "--wind", "{tmp}/gale.csv"], "wind_speed: value 1e+308"),
    (["montecarlo", "-n", "4", "--scheduler", "tcp://127.0.0.1:1", "--out", "{tmp}/mc"], "no Dask scheduler answered"),
]


@pytest.mark.parametrize("argv, message", HOSTILE, ids=[" ".join(a).replace("{tmp}/", "") for a, _ in HOSTILE])
def test_hostile_input_is_refused_in_one_line_with_nothing_written(tmp_path, argv, message):
    import subprocess
    import sys
    _hostile_files(tmp_path)
    before = set(tmp_path.rglob("*"))
    out = subprocess.run([sys.executable, "-m", "rocket_sim.cli", *[a.format(tmp=tmp_path) for a in argv]],
                         capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert out.returncode == 2, out.stdout[-2000:] + out.stderr[-2000:]
    assert message in out.stderr and "Traceback" not in out.stderr, out.stderr
    assert len([line for line in out.stderr.splitlines() if "error" in line]) == 1, out.stderr
    assert set(tmp_path.rglob("*")) == before  # nothing half-written


@pytest.mark.parametrize("motor, message", [
    ({"reshape": {"burn_time": 3.0}}, r"motor.reshape.total_impulse: required key is missing"),
    ({"reshape": {"burn_time": -1.0, "total_impulse": 2000.0}}, r"motor.reshape.burn_time: must be positive"),
    ({"cut_at": 0.0}, r"motor.cut_at: must be positive"),
    ({"file": None, "thrust": {"t": [0.0, 1.0], "values": [0.0, 0.0]}, "propellant_mass": 1.0, "total_mass": 2.0,
      "length": 0.5, "diameter": 0.05, "reshape": {"burn_time": 2.0, "total_impulse": 100.0}},
     r"motor.reshape: motor motor: a curve without thrust cannot be reshaped"),
    ({"table": {"t": [0.0, 3.0], "thrust": [900.0, 900.0], "mass": [4.0, 2.5], "x_cm": [0.3, 0.5],
                "i_xx": [0.1, 0.06], "i_zz": [0.003, 0.002]}, "length": 0.9, "diameter": 0.075, "file": None,
      "cut_at": 2.0}, r"motor.cut_at: cuts a thrust curve \(file or thrust\), not a motor table"),
])
def test_a_reshaped_or_cut_motor_s_bad_keys_are_named(rocket_dir, motor, message):
    data = paper_data()
    data["motor"]["file"] = str(PAPER.parent / data["motor"]["file"])
    data["motor"].update(motor)
    data["motor"] = {k: v for k, v in data["motor"].items() if v is not None}
    with pytest.raises(InputError, match=message):
        load_rocket(write(rocket_dir, data))


def test_a_reshaped_motor_flies_the_burn_time_and_impulse_given(rocket_dir):
    data = paper_data()
    data["motor"]["file"] = str(PAPER.parent / data["motor"]["file"])
    data["motor"]["reshape"] = {"burn_time": 4.0, "total_impulse": 2500.0}
    data["motor"]["cut_at"] = 3.0
    rocket = load_rocket(write(rocket_dir, data)).rocket
    t, thrust = rocket.thrust.axis, rocket.thrust.column("thrust")
    # The cut comes first, then the reshape of what is left.
    assert rocket.burnout_time == pytest.approx(4.0, abs=1e-5)
    assert np.trapezoid(thrust, t) == pytest.approx(2500.0, rel=1e-6)


@pytest.mark.parametrize("drag, message", [
    ({"c_d": 0.5, "file_power_off": "off.csv"}, r"drag.file_power_off: a power-off drag curve goes with 'file'"),
    ({"file": "on.csv", "file_power_off": 5}, r"drag.file_power_off: expected a file name or a name, got 5"),
])
def test_a_power_off_drag_file_s_bad_forms_are_named(rocket_dir, drag, message):
    (rocket_dir / "on.csv").write_text("mach,c_d\n0,0.5\n1,0.6\n")
    ndrt = PAPER.parent / "ndrt_2020.yaml"
    data = yaml.safe_load(ndrt.read_text())
    data["motor"]["file"] = str(ndrt.parent / data["motor"]["file"])
    data["launch"].pop("weather")
    data["drag"] = drag
    with pytest.raises(InputError, match=message):
        load_rocket(write(rocket_dir, data))


def _first_chute(d, **deploy):
    d["recovery"]["parachutes"][0]["deploy"] = deploy or "previous"


def _air_start(d, z, vz):
    del d["launch"]["tower"]
    d["launch"]["initial"] = {"position": [0, 0, z], "velocity": [0, 0, vz]}


IMPOSSIBLE = [
    ("previous first", lambda d: _first_chute(d), "recovery.parachutes[0].deploy: previous on the first parachute"),
    ("below the pad", lambda d: _air_start(d, -5, 10), "launch.initial.position: the start must not be below the pad"),
    ("on the ground falling", lambda d: _air_start(d, 0, -3), "launch.initial.velocity: starts on the ground moving down"),
    ("no air", lambda d: d["launch"].setdefault("site", {}).update(altitude=90000.0),
     "launch.site.altitude: 90000 m is above the standard atmosphere's table"),
]


@pytest.mark.parametrize("label, change, message", IMPOSSIBLE, ids=[c[0] for c in IMPOSSIBLE])
def test_a_description_that_cannot_mean_what_it_says_is_refused(rocket_dir, label, change, message):
    with pytest.raises(InputError, match=re.escape(message)):
        load_rocket(write(rocket_dir, edited(change)))


def test_a_trigger_that_can_never_fire_is_said_once(rocket_dir):
    """A parachute 1e6 s after burnout would land the rocket at 176 m/s without a word."""
    path = write(rocket_dir, edited(lambda d: _first_chute(d, after_burnout=1e6)))
    with pytest.warns(InputWarning) as caught:
        load_rocket(path)
    said = [str(w.message) for w in caught if "can never open" in str(w.message)]
    assert len(said) == 1 and "recovery.parachutes[0].deploy" in said[0] and "integration.max_time" in said[0]


def test_a_main_set_above_the_apogee_is_said_after_the_flight(rocket_dir):
    """An altimeter opens a canopy set to 30 km 'on the way down' as soon as the descent begins."""
    from rocket_sim import api
    path = write(rocket_dir, edited(lambda d: d["recovery"]["parachutes"][1].update(deploy={"altitude": 30000.0})))
    with pytest.warns(InputWarning) as caught:
        result = api.fly(load_rocket(path))
    said = [str(w.message) for w in caught if "above the apogee" in str(w.message)]
    apogee = result.bodies["rocket"].event("apogee")
    assert result.bodies["rocket"].event("main").t == pytest.approx(apogee.t, abs=1e-6)
    assert len(said) == 1 and "recovery.parachutes[1].deploy: main is set to open at 30000 m" in said[0]


def test_a_main_below_the_apogee_flies_without_a_word(rocket_dir):
    import warnings

    from rocket_sim import api
    with warnings.catch_warnings():
        warnings.simplefilter("error", InputWarning)
        api.fly(load_rocket(write(rocket_dir, paper_data())))


def test_a_brake_that_closes_before_it_opens_is_said(rocket_dir):
    """Opened 1 s after burnout (about 4.8 s), closed at 2 s: it would log brakes_open and add no drag."""
    brakes = {"name": "brakes", "c_d": 1.0, "area": 0.01, "open": {"after_burnout": 1.0}, "close": {"time": 2.0}}
    path = write(rocket_dir, edited(lambda d: d.update(drag_devices=[brakes])))
    with pytest.warns(InputWarning, match=r"drag_devices\[0\]: brakes closes at 2 s, before it opens at"):
        load_rocket(path)
