"""OpenRocket designs: each component type against a hand calculation, and the shipped real designs
against the simulations OpenRocket stored in them."""
import json
import math
import zipfile
from pathlib import Path

import numpy as np
import pytest

from rocket_sim.analysis.validation import openrocket
from rocket_sim.cli import main
from rocket_sim.core.atmosphere import Atmosphere
from rocket_sim.flight.scenarios import fly
from rocket_sim.io.config import load_rocket
from rocket_sim.io.errors import InputError
from rocket_sim.io.openrocket import atmosphere, import_ork, load_ork, read_ork, simulations
from rocket_sim.io.profile import load_atmosphere

DESIGNS = Path(__file__).resolve().parents[1] / "rocket_sim" / "data" / "openrocket"
GRP, CARD, NYLON, LINE = 1850.0, 680.0, 0.067, 0.0023


def _material(density, kind="bulk"):
    return f'<material type="{kind}" density="{density}">m</material>'


def _offset(method, value):
    return f'<axialoffset method="{method}">{value}</axialoffset>'


def design(children_of_tube="", nose_extra="", stage_extra="", tube_radius="auto", sims=""):
    """A small .ork XML: a conical nose cone (0.2 m, radius 0.025, 1 mm GRP) and a 0.8 m tube holding
    ``children_of_tube``; a motor mount inner tube for a 0.1 m motor."""
    return f"""<?xml version='1.0' encoding='utf-8'?>
<openrocket version="1.10" creator="test"><rocket><name>hand</name><subcomponents>
<stage><name>Sustainer</name>{stage_extra}<subcomponents>
  <nosecone><name>Nose</name>{_material(GRP)}<length>0.2</length><thickness>0.001</thickness>
    <shape>conical</shape><aftradius>0.025</aftradius>{nose_extra}</nosecone>
  <bodytube><name>Tube</name>{_material(CARD)}<length>0.8</length><thickness>0.001</thickness>
    <radius>{tube_radius}</radius><subcomponents>
    <innertube><name>Mount</name>{_offset("bottom", "0.0")}{_material(CARD)}<length>0.1</length>
      <outerradius>0.0125</outerradius><thickness>0.0005</thickness>
      <motormount><overhang>0.01</overhang><motor configid="c1"><designation>X100</designation>
      <diameter>0.024</diameter><length>0.1</length></motor></motormount></innertube>
    {children_of_tube}
  </subcomponents></bodytube>
</subcomponents></stage></subcomponents></rocket>
<simulations>{sims}</simulations></openrocket>"""


def write(tmp_path, xml, name="hand.ork", zipped=True):
    path = tmp_path / name
    if zipped:
        with zipfile.ZipFile(path, "w") as z:
            z.writestr("rocket.ork", xml)
    else:
        path.write_text(xml)
    return path


MOTOR = DESIGNS / ".." / "motors" / "Cesaroni_2765L730-P.eng"


def component(imported, name):
    return next(c for c in imported.data["components"] if c["name"] == name)


def test_shells_and_fins_have_their_materials_mass(tmp_path):
    fins = (f'<trapezoidfinset><name>Fins</name>{_offset("bottom", "0.0")}{_material(GRP)}<fincount>3</fincount>'
            "<thickness>0.003</thickness><rootchord>0.1</rootchord><tipchord>0.05</tipchord><height>0.06</height>"
            "<sweeplength>0.04</sweeplength><cant>1.5</cant></trapezoidfinset>")
    imported = import_ork(write(tmp_path, design(fins)), MOTOR)
    nose, tube, fin = component(imported, "Nose"), component(imported, "Tube"), component(imported, "Fins")
    # A cone less the cone inside it by the wall's thickness along the normal, a tube's wall annulus,
    # and three plates.
    k = 0.025 / 0.2
    x0 = 0.001 * math.sqrt(1 + k * k) / k  # where the inner cone starts
    assert nose["mass"] == pytest.approx(GRP * math.pi * k * k * (0.2**3 - (0.2 - x0) ** 3) / 3, rel=1e-3)
    assert tube["radius"] == 0.025  # "auto": the nose cone's aft radius
    assert tube["mass"] == pytest.approx(CARD * math.pi * (0.025**2 - 0.024**2) * 0.8, rel=1e-6)
    assert fin["mass"] == pytest.approx(GRP * 0.003 * 3 * (0.1 + 0.05) / 2 * 0.06, rel=1e-9)
    assert fin["position"] == pytest.approx(1.0 - 0.1) and fin["cant_deg"] == 1.5 and fin["body_radius"] == 0.025
    # The motor: aft end at the mount's aft end plus the overhang.
    assert imported.data["motor"]["position"] == pytest.approx(1.0 + 0.01 - 0.1)


def test_inner_parts_are_point_masses_where_openrocket_places_them(tmp_path):
    parts = (f'<centeringring><name>Ring</name>{_offset("bottom", "-0.05")}{_material(GRP)}<length>0.004</length>'
             "<outerradius>auto</outerradius><innerradius>auto</innerradius></centeringring>"
             f'<tubecoupler><name>Coupler</name>{_offset("top", "0.1")}{_material(GRP)}<length>0.1</length>'
             "<outerradius>auto</outerradius><thickness>0.002</thickness><subcomponents>"
             f'<bulkhead><name>Bulkhead</name>{_offset("middle", "0.0")}{_material(GRP)}<length>0.005</length>'
             "<outerradius>auto</outerradius></bulkhead></subcomponents></tubecoupler>"
             f'<masscomponent><name>Avionics</name>{_offset("absolute", "0.5")}<mass>0.2</mass>'
             "<packedlength>0.06</packedlength></masscomponent>"
             f'<parachute><name>Main</name>{_offset("top", "0.3")}{_material(NYLON, "surface")}<cd>1.5</cd>'
             f'<diameter>0.9</diameter><linecount>8</linecount><linelength>0.8</linelength>'
             f'<linematerial type="line" density="{LINE}">l</linematerial><packedlength>0.08</packedlength>'
             "<deployevent>altitude</deployevent><deployaltitude>200</deployaltitude><deploydelay>0.5</deploydelay>"
             "</parachute>"
             f'<shockcord><name>Cord</name>{_offset("top", "0.2")}{_material(0.01, "line")}<cordlength>3.0</cordlength>'
             "<packedlength>0.05</packedlength></shockcord>"
             f'<railbutton><name>Buttons</name>{_offset("top", "0.4")}{_material(1400.0)}<instancecount>2</instancecount>'
             "<instanceseparation>0.3</instanceseparation><outerdiameter>0.01</outerdiameter>"
             "<innerdiameter>0.008</innerdiameter><height>0.01</height><baseheight>0.002</baseheight>"
             "<flangeheight>0.002</flangeheight></railbutton>")
    imported = import_ork(write(tmp_path, design(parts)), MOTOR)
    inner = 0.025 - 0.001  # the tube's inner radius: what "auto" outer radii take
    ring = component(imported, "Ring")
    assert ring["mass"] == pytest.approx(GRP * math.pi * (inner**2 - 0.0125**2) * 0.004)  # inner: the mount tube
    assert ring["position"] == pytest.approx(0.2 + 0.8 - 0.004 - 0.05 + 0.002)
    coupler = component(imported, "Coupler")
    assert coupler["mass"] == pytest.approx(GRP * math.pi * (inner**2 - (inner - 0.002) ** 2) * 0.1)
    assert coupler["position"] == pytest.approx(0.2 + 0.1 + 0.05)
    bulkhead = component(imported, "Bulkhead")
    assert bulkhead["mass"] == pytest.approx(GRP * math.pi * (inner - 0.002) ** 2 * 0.005)
    assert bulkhead["position"] == pytest.approx(0.35)  # the middle of the coupler
    assert component(imported, "Avionics")["position"] == pytest.approx(0.53)  # absolute: from the nose tip
    chute = component(imported, "Main")
    assert chute["mass"] == pytest.approx(NYLON * math.pi * 0.45**2 + LINE * 8 * 0.8)
    assert chute["position"] == pytest.approx(0.2 + 0.3 + 0.04)
    assert component(imported, "Cord")["mass"] == pytest.approx(0.03)
    button = math.pi / 4 * (0.01**2 * 0.004 + 0.008**2 * 0.006)
    buttons = component(imported, "Buttons")
    assert buttons["mass"] == pytest.approx(1400.0 * 2 * button)
    assert buttons["type"] == "rail_button" and buttons["position"] == pytest.approx(0.2 + 0.4)
    assert (buttons["count"], buttons["separation"], buttons["diameter"], buttons["height"]) == (2, 0.3, 0.01, 0.01)
    assert (buttons["inner_diameter"], buttons["inner_height"]) == (0.008, pytest.approx(0.006))
    assert imported.data["recovery"]["parachutes"] == [
        {"name": "Main", "c_d": 1.0, "area": pytest.approx(1.5 * math.pi * 0.45**2), "deploy": {"altitude": 200.0},
         "delay": 0.5}]


def test_overrides_replace_a_mass_a_cg_and_scale_a_stage(tmp_path):
    part = (f'<masscomponent><name>Ballast</name>{_offset("top", "0.1")}<mass>0.1</mass><packedlength>0.02</packedlength>'
            "<overridemass>0.3</overridemass><overridecg>0.015</overridecg></masscomponent>")
    imported = import_ork(write(tmp_path, design(part)), MOTOR)
    ballast = component(imported, "Ballast")
    assert ballast["mass"] == 0.3 and ballast["position"] == pytest.approx(0.2 + 0.1 + 0.015)
    coupler = (f'<tubecoupler><name>Bay</name>{_offset("top", "0.2")}{_material(GRP)}<length>0.1</length>'
               "<outerradius>auto</outerradius><thickness>0.002</thickness><overridemass>0.5</overridemass>"
               "<overridesubcomponentsmass>true</overridesubcomponentsmass><subcomponents>"
               f'<masscomponent><name>Altimeter</name>{_offset("top", "0.02")}<mass>0.05</mass></masscomponent>'
               "</subcomponents></tubecoupler>")
    bay = import_ork(write(tmp_path, design(coupler)), MOTOR)
    assert component(bay, "Bay")["mass"] + component(bay, "Altimeter")["mass"] == pytest.approx(0.5)
    whole = import_ork(write(tmp_path, design(part, stage_extra="<overridemass>2.0</overridemass>"
                                                  "<overridesubcomponentsmass>true</overridesubcomponentsmass>")), MOTOR)
    masses = [c["mass"] for c in whole.data["components"]]
    assert sum(masses) == pytest.approx(2.0, rel=1e-5)
    # Scaled alike: the stage's CG stays where its parts put it.
    alone = [c["mass"] for c in imported.data["components"]]
    np.testing.assert_allclose(np.array(masses) / np.array(alone), 2.0 / sum(alone), rtol=1e-4)


def test_a_15_03_stage_override_covers_its_parts_as_22_02_writes_it(tmp_path):
    """OpenRocket 15.03 writes one <overridesubcomponents> where later versions write one per kind: a
    stage's mass override scales all its parts either way (the Hybrid example's CG was 4.2 % off
    while the older flag was not read). ``false`` overrides the component alone."""
    def masses(flag):
        return [c["mass"] for c in import_ork(write(tmp_path, design(stage_extra=f"<overridemass>2.0</overridemass>{flag}")),
                                              MOTOR).data["components"]]
    old = masses("<overridesubcomponents>true</overridesubcomponents>")
    new = masses("<overridesubcomponentsmass>true</overridesubcomponentsmass>")
    assert old == pytest.approx(new) and sum(old) == pytest.approx(2.0, rel=1e-5)
    assert sum(masses("<overridesubcomponents>false</overridesubcomponents>")) != pytest.approx(2.0, rel=1e-3)


def test_a_parachute_opened_at_a_stage_separation_a_design_lacks_is_one_line(tmp_path):
    """The lower stage's separation as a deployment event is flown for two stages (TARC, in
    test_openrocket_older); in a one-stage design there is none to open at: refused naming the device."""
    with zipfile.ZipFile(DESIGNS / "Dual parachute deployment.ork") as z:
        xml = z.read("rocket.ork").decode()
    edited = xml.replace("<deployevent>apogee</deployevent>", "<deployevent>lowerstageseparation</deployevent>", 1)
    assert edited != xml
    with pytest.raises(InputError, match=r"opens at the lower stage's separation, and there is none"):
        import_ork(write(tmp_path, edited, "lone.ork"))


def test_elliptical_and_free_form_fins_lugs_streamers_and_transitions(tmp_path):
    parts = (f'<ellipticalfinset><name>Ellipse</name>{_offset("bottom", "0.0")}{_material(GRP)}<fincount>4</fincount>'
             "<thickness>0.002</thickness><rootchord>0.12</rootchord><height>0.05</height></ellipticalfinset>"
             f'<freeformfinset><name>Free</name>{_offset("top", "0.3")}{_material(GRP)}<fincount>3</fincount>'
             '<thickness>0.002</thickness><finpoints><point x="0.0" y="0.0"/><point x="0.02" y="0.04"/>'
             '<point x="0.06" y="0.04"/><point x="0.08" y="0.0"/></finpoints></freeformfinset>'
             f'<launchlug><name>Lug</name>{_offset("middle", "0.0")}{_material(CARD)}<length>0.05</length>'
             "<radius>0.005</radius><thickness>0.0005</thickness></launchlug>"
             f'<streamer><name>Streamer</name>{_offset("top", "0.1")}{_material(0.05, "surface")}'
             "<striplength>1.2</striplength><stripwidth>0.1</stripwidth><cd>0.6</cd>"
             "<deployevent>apogee</deployevent><packedlength>0.03</packedlength></streamer>")
    transition = (f"<transition><name>Boattail</name>{_material(GRP)}<length>0.1</length><thickness>0.001</thickness>"
                  "<shape>conical</shape><foreradius>auto</foreradius><aftradius>0.02</aftradius></transition>")
    xml = design(parts).replace("</bodytube>\n</subcomponents></stage>", f"</bodytube>{transition}</subcomponents></stage>")
    imported = import_ork(write(tmp_path, xml), MOTOR)
    ellipse, free = component(imported, "Ellipse"), component(imported, "Free")
    # A half ellipse of root c and height s has area pi c s / 4; the 24-point outline is within 1 %.
    assert ellipse["mass"] == pytest.approx(GRP * 0.002 * 4 * math.pi * 0.12 * 0.05 / 4, rel=0.01)
    assert free["mass"] == pytest.approx(GRP * 0.002 * 3 * (0.08 + 0.04) / 2 * 0.04, rel=1e-9)
    assert free["position"] == pytest.approx(0.2 + 0.3)
    lug = component(imported, "Lug")
    assert lug["mass"] == pytest.approx(CARD * math.pi * (0.005**2 - 0.0045**2) * 0.05)
    assert lug["position"] + lug["length"] / 2 == pytest.approx(0.2 + 0.4)  # "middle": centred on the tube
    assert (lug["type"], lug["radius"], lug["inner_radius"], lug["count"]) == ("launch_lug", 0.005, pytest.approx(0.0045), 1)
    assert component(imported, "Streamer")["mass"] == pytest.approx(0.05 * 1.2 * 0.1)
    assert imported.data["recovery"]["parachutes"][0]["area"] == pytest.approx(0.6 * 1.2 * 0.1)
    tail = component(imported, "Boattail")
    assert (tail["fore_radius"], tail["aft_radius"]) == (0.025, 0.02)  # auto: the tube's radius
    wall = 0.001 * math.sqrt(1 + 0.05**2)  # the thickness across the axis of a wall sloping 0.05
    assert tail["mass"] == pytest.approx(GRP * math.pi * (2 * wall * (0.025 + 0.02) / 2 - wall**2) * 0.1, rel=1e-3)


def test_refusals_name_the_component_in_one_line(tmp_path):
    tube_fins = "<tubefinset><name>Tube fin set</name></tubefinset>"
    with pytest.raises(InputError, match="'Tube fin set': tube fins are not supported yet"):
        import_ork(write(tmp_path, design(tube_fins)), MOTOR)
    cluster = design().replace("<outerradius>0.0125</outerradius>",
                               "<outerradius>0.0125</outerradius><clusterconfiguration>3-ring</clusterconfiguration>")
    with pytest.raises(InputError, match="'Mount': a motor cluster \\(3-ring\\) is not supported yet"):
        import_ork(write(tmp_path, cluster), MOTOR)
    with pytest.raises(InputError, match="give --motor FILE.eng"):
        import_ork(write(tmp_path, design()))
    junk = tmp_path / "junk.ork"
    junk.write_bytes(b"PK\x03\x04 not really a zip")
    with pytest.raises(InputError, match="junk.ork"):
        import_ork(junk)
    with pytest.raises(InputError, match="not OpenRocket XML"):
        import_ork(write(tmp_path, "<openrocket><rocket>", zipped=False))
    assert main(["fly", str(DESIGNS / "Tube fin rocket.ork")]) == 2


def test_import_writes_a_commented_description_that_flies_like_the_design(tmp_path, capsys):
    ork = DESIGNS / "Dual parachute deployment.ork"
    assert main(["import", str(ork), "-o", str(tmp_path / "dual.yaml")]) == 0
    text = (tmp_path / "dual.yaml").read_text()
    assert "# <rootchord>" in text and "Fiberglass 1850 kg/m^3" in text and "weather: dual_weather.csv" in text
    written = load_rocket(tmp_path / "dual.yaml")
    direct, _ = load_ork(ork)
    assert written.rocket.mass_properties(0.0)[0] == pytest.approx(direct.rocket.mass_properties(0.0)[0], rel=1e-5)
    assert written.tower.length == pytest.approx(3.048)


@pytest.mark.slow
def test_dual_deploy_against_openrocket_stored_simulations():
    """Every simulation stored in the design: mass and CG within 1 %, CP within 2 % (its first finite
    value, at OpenRocket's angle of attack and Mach), apogee within 1 % with OpenRocket's drag curve
    (the design, motor and launch as OpenRocket flew them), and within 1 % with this project's own
    drag estimate (the same build-up from the components)."""
    rows = openrocket(DESIGNS / "Dual parachute deployment.ork")
    figures = [r for r in rows if r["figure"] != "warnings"]
    assert len({r["simulation"] for r in figures}) == 6
    for row in figures:
        bound = {"mass_kg": 1.0, "x_cm_m": 1.0, "x_cp_m": 2.0}.get(row["figure"])
        if bound:
            assert abs(row["difference_percent"]) < bound, row
        if row["figure"] == "margin_cal":  # 0.05 calibre: the 2 % it was held to, of these 2.7-3.8 cal margins
            assert abs(row["difference_cal"]) < 0.05, row
        if row["figure"] == "apogee_m":
            assert abs(row["difference_percent_with_openrocket_drag"]) < 1.0, row
            assert abs(row["difference_percent"]) < 1.0, row
        if row["figure"] == "max_speed_mps":
            assert abs(row["difference_percent_with_openrocket_drag"]) < 1.0, row


@pytest.mark.slow
def test_two_stages_become_this_projects_stages():
    """The stack flies on the booster's motor carrying the loaded upper motor, separates and ignites
    when OpenRocket's simulation did; mass within 1 %, CP within 2 %, the upper stage's apogee within
    1 % of OpenRocket's with its drag curve and within 2 % with this project's estimate."""
    config, imported = load_ork(DESIGNS / "Two stage high power rocket.ork")
    stages = config.stages
    assert stages.separation_time == pytest.approx(1.535) and stages.upper_ignition_delay == pytest.approx(0.0)
    # The parts at ignition make up the stack: its mass and (the booster from its own fore end) its CG.
    (m, x, *_), _ = config.rocket.mass_properties(0.0)
    (m_u, x_u, *_), _ = stages.upper.mass_properties(0.0)
    (m_b, x_b, *_), _ = stages.booster.mass_properties(0.0)
    x_sep = sum(c["length"] for c in imported.data["stages"]["upper"]["components"]
                if c["type"] in ("nose_cone", "body_tube", "transition"))
    assert m == pytest.approx(m_u + m_b, rel=1e-9)
    assert x == pytest.approx((m_u * x_u + m_b * (x_b + x_sep)) / m, rel=1e-6)
    rows = openrocket(DESIGNS / "Two stage high power rocket.ork")
    for row in (r for r in rows if r["figure"] != "warnings"):
        bound = {"mass_kg": 1.0, "x_cm_m": 1.0, "x_cp_m": 2.0}.get(row["figure"])
        if bound:
            assert abs(row["difference_percent"]) < bound, row
        if row["figure"] == "apogee_m":
            assert abs(row["difference_percent_with_openrocket_drag"]) < 1.0, row
            assert abs(row["difference_percent"]) < 2.0, row


def test_ejection_charge_opens_the_motors_delay_after_burnout(tmp_path):
    chute = (f'<parachute><name>Chute</name>{_offset("top", "0.3")}{_material(NYLON, "surface")}<cd>1.5</cd>'
             "<diameter>0.5</diameter><packedlength>0.05</packedlength><deployevent>ejection</deployevent>"
             "<deploydelay>0.5</deploydelay></parachute>")
    xml = design(chute).replace("<length>0.1</length></motor>", "<length>0.1</length><delay>4.0</delay></motor>")
    imported = import_ork(write(tmp_path, xml), MOTOR)
    (entry,) = imported.data["recovery"]["parachutes"]
    assert (entry["deploy"], entry["delay"]) == ({"after_burnout": 4.0}, 0.5)
    plugged = import_ork(write(tmp_path, design(chute), "plugged.ork"), MOTOR)
    assert plugged.data["recovery"]["parachutes"][0]["deploy"] == "apogee"
    assert any("no delay (a plugged motor)" in w for w in plugged.warnings)


@pytest.mark.parametrize("name", ["Dual parachute deployment.ork", "Two stage high power rocket.ork"])
def test_the_air_is_the_air_openrocket_stored(name):
    """OpenRocket's stored Air temperature and Air pressure along every simulated flight against this
    project's atmosphere at the same altitudes: within OpenRocket's own linear interpolation between
    500 m knots (up to 4.5e-4 of the pressure) and its 4 significant digits (5e-4)."""
    for sim in simulations(read_ork(DESIGNS / name)):
        air = Atmosphere(float(sim.conditions.get("launchaltitude") or 0.0))
        z, stored_t, stored_p = (sim.series[k] for k in ("Altitude", "Air temperature", "Air pressure"))
        ok = np.isfinite(z) & np.isfinite(stored_p)
        state = np.array([air(h) for h in z[ok]])
        assert state[:, 1] == pytest.approx(stored_t[ok], abs=0.02), sim.name
        assert state[:, 2] == pytest.approx(stored_p[ok], rel=1e-3), sim.name


def test_launch_temperature_and_pressure_fly_as_openrockets_extended_isa(tmp_path, capsys):
    with zipfile.ZipFile(DESIGNS / "Dual parachute deployment.ork") as z:
        xml = z.read("rocket.ork").decode()
    hot = xml.replace('<atmosphere model="isa"/>', '<atmosphere model="extendedisa"><basetemperature>308.15'
                      '</basetemperature><basepressure>97000</basepressure></atmosphere>')
    assert hot != xml
    imported = import_ork(write(tmp_path, hot, "hot.ork"))
    assert imported.launch_air == (308.15, 97000.0)
    assert not any("atmosphere" in w for w in imported.warnings)
    air = atmosphere(imported)
    rho, temperature, pressure, *_ = air(0.0)
    assert (temperature, pressure) == pytest.approx((308.15, 97000.0))
    assert air(11000.0 - air.site_altitude)[1] == pytest.approx(216.65, abs=1e-6)
    # The import writes the same air beside the description, and the hot, thin day climbs higher.
    assert main(["import", str(tmp_path / "hot.ork"), "-o", str(tmp_path / "hot.yaml")]) == 0
    config = load_rocket(tmp_path / "hot.yaml")
    written = load_atmosphere(config.weather, config.site)
    for height in (0.0, 1234.0, 3000.0):
        assert written(height)[:3] == pytest.approx(air(height)[:3], rel=1e-5)
    cold = import_ork(write(tmp_path, xml, "isa.ork"))
    assert cold.launch_air is None
    assert fly(config, written).summary()["apogee_m"] > fly(config, atmosphere(cold)).summary()["apogee_m"] * 1.02
    odd = import_ork(write(tmp_path, xml.replace('model="isa"', 'model="extendedisa"'), "odd.ork"))
    assert odd.launch_air is None and any("standard atmosphere" in w for w in odd.warnings)


@pytest.mark.parametrize("edit, message", [
    (('<atmosphere model="isa"/>', '<atmosphere model="extendedisa"><basetemperature>hot</basetemperature>'
      '<basepressure>97000</basepressure></atmosphere>'), "simulation 'Simulation 1' <conditions>: not a number"),
    (("<windaverage>2.0</windaverage>", "<windaverage>breezy</windaverage>"), "<conditions>: not a number"),
    (("<datapoint>", "<datapoint>x,"), "<simulations>: a stored simulation holds a value that is not a number"),
])
def test_a_stored_simulation_that_is_not_numbers_is_one_line(tmp_path, capsys, edit, message):
    with zipfile.ZipFile(DESIGNS / "Dual parachute deployment.ork") as z:
        xml = z.read("rocket.ork").decode()
    assert edit[0] in xml
    bad = write(tmp_path, xml.replace(edit[0], edit[1], 1), "bad.ork")
    for command in (["fly", str(bad)], ["validate", "--openrocket", str(bad)]):
        assert main(command) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert message in err[-1] and "bad.ork" in err[-1] and "Traceback" not in "".join(err)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["Chute release.ork", "A simple model rocket.ork", "rocket_with_elliptical_fins.ork"])
def test_every_stored_simulation_within_5_percent_of_openrocket(name):
    """The issue's goal for every design this project flies: mass and CG within 1 %, CP within 2 %, and
    the apogee within 5 % of OpenRocket's with this project's own drag estimate, the motor's ejection
    charge opening the parachute when OpenRocket's did (the model rocket's "too short delay" opens it
    3 s after burnout, on the way up)."""
    rows = [r for r in openrocket(DESIGNS / name) if r["figure"] != "warnings"]
    checked = {r["figure"] for r in rows} & {"mass_kg", "x_cm_m", "x_cp_m", "apogee_m"}
    assert checked == {"mass_kg", "x_cm_m", "x_cp_m", "apogee_m"}, checked  # no figure goes unchecked
    for row in rows:
        bound = {"mass_kg": 1.0, "x_cm_m": 1.0, "x_cp_m": 2.0, "apogee_m": 5.0}.get(row["figure"])
        if bound:
            assert abs(row["difference_percent"]) < bound, row


def test_deployment_of_the_chosen_flight_configuration():
    """A device's default deployment (here: the ejection charge) gives way to the one its flight
    configuration sets (the two-stage design's sustainer: drogue at apogee, main at 152.4 m)."""
    imported = import_ork(DESIGNS / "Two stage high power rocket.ork")
    upper = imported.data["stages"]["upper"]["recovery"]["parachutes"]
    assert [(c["name"], c["deploy"]) for c in upper] == [("Sustainer Drogue", "apogee"),
                                                         ("Sustainer Main", {"altitude": 152.4})]
    assert [c["deploy"] for c in imported.data["stages"]["booster"]["recovery"]["parachutes"]] == ["apogee"]


def test_a_capped_shoulder_adds_its_disc(tmp_path):
    shoulder = ("<aftshoulderradius>0.024</aftshoulderradius><aftshoulderlength>0.05</aftshoulderlength>"
                "<aftshoulderthickness>0.002</aftshoulderthickness><aftshouldercapped>true</aftshouldercapped>")
    imported = import_ork(write(tmp_path, design(nose_extra=shoulder)), MOTOR)
    tube = component(imported, "Nose aft shoulder")
    assert tube["mass"] == pytest.approx(GRP * math.pi * (0.024**2 - 0.022**2) * 0.05)
    cap = component(imported, "Nose aft shoulder cap")
    assert cap["mass"] == pytest.approx(GRP * math.pi * 0.024**2 * 0.002)
    assert cap["position"] == pytest.approx(0.2 + 0.05 - 0.001)  # the disc closes the shoulder's end


def _fins(placement):
    return (f'<trapezoidfinset><name>Fins</name>{placement}{_material(GRP)}<fincount>3</fincount>'
            "<thickness>0.003</thickness><rootchord>0.1</rootchord><tipchord>0.05</tipchord><height>0.06</height>"
            "</trapezoidfinset>")


def test_both_placement_forms_openrocket_has_written_place_a_part_alike(tmp_path):
    """OpenRocket 15.03 (format 1.6) writes <position type=...>, later releases <axialoffset method=...>."""
    old = import_ork(write(tmp_path, design(_fins('<position type="bottom">-0.01</position>')), "old.ork"), MOTOR)
    new = import_ork(write(tmp_path, design(_fins(_offset("bottom", "-0.01"))), "new.ork"), MOTOR)
    assert component(old, "Fins")["position"] == component(new, "Fins")["position"] == pytest.approx(0.2 + 0.8 - 0.1 - 0.01)


def test_a_part_whose_placement_cannot_be_read_is_named_not_put_at_the_top(tmp_path):
    with pytest.raises(InputError, match=r"'Fins'.*its placement cannot be read: no <axialoffset> nor <position>"):
        import_ork(write(tmp_path, design(_fins(""))), MOTOR)


def test_validate_takes_a_motor_file(tmp_path):
    import subprocess
    import sys
    design = DESIGNS / "older" / "Roll-stabilized rocket (OpenRocket 15.03).ork"
    flown = subprocess.run([sys.executable, "-m", "rocket_sim.cli", "validate", "--openrocket", str(design), "--json",
                            "--motor", str(DESIGNS.parent / "motors" / "Cesaroni_4895L1395-P.eng")],
                           capture_output=True, text=True, timeout=300)
    assert flown.returncode == 0, flown.stderr[-2000:]
    rows = [r for r in json.loads(flown.stdout) if r["figure"] == "mass_kg"]
    # Another motor than the one OpenRocket flew: the launch mass is that motor's, not OpenRocket's.
    assert rows and all(abs(r["difference_percent"]) > 1.0 for r in rows)


def test_a_damaged_zip_is_said_to_be_one(tmp_path):
    cut = tmp_path / "cut.ork"
    cut.write_bytes((DESIGNS / "Chute release.ork").read_bytes()[:30000])
    with pytest.raises(InputError, match="cut.ork: the zip is damaged"):
        read_ork(cut)


def test_validate_with_no_flight_data_says_so_and_fails(tmp_path):
    """Nothing validated is not a success: no '[]' and exit 0."""
    import subprocess
    import sys
    path = write(tmp_path, design())
    out = subprocess.run([sys.executable, "-m", "rocket_sim.cli", "validate", "--openrocket", str(path), "--json"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and "no stored simulation holds flight data" in out.stderr and out.stdout == ""


def test_a_stability_margin_is_compared_in_calibres_not_percent():
    """A margin near zero (OpenRocket -0.016 cal, ours +0.035) would print as -321 %."""
    rows = [r for r in openrocket(DESIGNS / "A simple model rocket.ork") if r["figure"] == "margin_cal"]
    assert rows and all("difference_percent" not in r for r in rows)
    assert all(r["difference_cal"] == pytest.approx(r["ours"] - r["openrocket"]) for r in rows)


def test_a_stored_simulation_cut_short_is_refused_not_flown_to_a_fraction(tmp_path):
    """Each simulation's series cut to its first 60 datapoints (ending inside the burn): a motor rebuilt
    from it would fly a fraction of the flight without a word."""
    from xml.etree import ElementTree
    with zipfile.ZipFile(DESIGNS / "Chute release.ork") as z:
        root = ElementTree.fromstring(z.read("rocket.ork"))
    for branch in root.iter("databranch"):
        for point in branch.findall("datapoint")[60:]:
            branch.remove(point)
    path = write(tmp_path, ElementTree.tostring(root, encoding="unicode"), "cut.ork")
    with pytest.raises(InputError, match=r"before the motor's burnout at 2\.3 s: the stored simulation is cut short"):
        import_ork(path)


def test_a_motor_class_gives_the_least_impulse_a_rebuilt_motor_may_have():
    from rocket_sim.io.openrocket.flights import _impulse_class_floor
    assert [_impulse_class_floor(d) for d in ("A8", "1/2A3", "G40W", "Cesaroni L730", "X100")] == [
        1.25, 0.625, 80.0, 2560.0, None]
