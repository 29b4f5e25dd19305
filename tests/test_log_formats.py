"""Real logs as teams have them: recognised from their content, read in the right units, and their
derived figures (velocity, apogee, glitches, flat channels) robust. The truths are the files' own other
columns, the other records of the same flight, published figures and closed forms."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rocket_sim.analysis.compare import altitude_rate, compare, log_from_result, speed_history
from rocket_sim.core.constants import G0
from rocket_sim.io.errors import InputError
from rocket_sim.io.logs import identify, load_log

DATA = Path(__file__).resolve().parent.parent / "rocket_sim" / "data"
FLEET, FLIGHTS = DATA / "fleet", DATA / "flights"
FT = 0.3048

RECOGNISED = [
    (FLIGHTS / "ndrt_2020" / "raven_flight_data.csv", "raven"),
    (FLIGHTS / "hedy_2025" / "cats_imu.csv", "cats"),
    (FLEET / "hedy" / "filtered_data_10hz.csv", "cats_filtered"),
    (FLEET / "hedy" / "flight_info_10hz.csv", "cats_flight_info"),
    (FLEET / "halcyon" / "altimeter_halcyon_10hz.csv", "euroc"),
    (FLEET / "juno3" / "cots_altimeter.csv", "rrc3"),
    (FLEET / "andromeda" / "flight_data.csv", "plain"),
    (FLEET / "astra" / "flight_data.csv", "plain"),
    (FLEET / "erebus" / "flight_data_filtered.csv", "plain"),
    (FLEET / "hedy" / "gnssInfo.csv", "gnss"),
    (FLEET / "halcyon" / "gnss_halcyon.csv", "gnss"),
    (FLEET / "juno3" / "cots_GNSS.csv", "gnss"),
]


@pytest.mark.parametrize("path, name", RECOGNISED, ids=[f"{p.parent.name}/{p.name}" for p, _ in RECOGNISED])
def test_every_shipped_log_is_recognised_from_its_content(path, name):
    found = identify(path)
    assert found.format == name
    if name == "gnss":
        with pytest.raises(InputError, match="a GNSS track, not a flight computer's log: give it with --gnss"):
            load_log(path)
        return
    log = load_log(path)
    assert log.has_altitude or log.has_axial
    assert log.format == found.title


def _at_rest_and_in_free_fall(log):
    """The axial specific force's median on the pad (before launch) and in the second before apogee."""
    t, a = log.accel_time, log.specific_force[:, 2]
    rest = np.median(a[t < log.launch_time - 0.05])
    top = log.apogee()[0]  # the second before it: these units hold their filter at 0 once past apogee
    return rest, np.median(a[(t > top - 1.5) & (t < top - 0.3)])


@pytest.mark.parametrize("path", [FLEET / "hedy" / "filtered_data_10hz.csv", FLEET / "hedy" / "flight_info_10hz.csv",
                                  FLEET / "halcyon" / "altimeter_halcyon_10hz.csv"], ids=lambda p: p.name)
def test_an_acceleration_with_gravity_taken_out_reads_as_the_specific_force(path):
    """These units write the acceleration less g (about 0 on the pad, -9.8 near apogee); read right,
    the specific force is +1 g at rest and about 0 in the near free fall at apogee."""
    found = identify(path)
    assert found.column_map["accel"]["z"]["offset"] == pytest.approx(G0)
    rest, top = _at_rest_and_in_free_fall(load_log(path))
    assert rest == pytest.approx(G0, abs=0.5) and abs(top) < 1.5


def test_the_three_records_of_hedy_s_flight_agree_on_its_apogee():
    """The CATS computer's raw barometer, its filtered altitude and its flight info, read each without a
    map, are one flight."""
    apogees = [load_log(p).apogee()[1] for p in (FLIGHTS / "hedy_2025" / "cats_imu.csv",
                                                 FLEET / "hedy" / "filtered_data_10hz.csv",
                                                 FLEET / "hedy" / "flight_info_10hz.csv")]
    assert max(apogees) / min(apogees) < 1.005


def test_an_rrc3_s_altitude_unit_comes_from_its_own_pressure(tmp_path):
    """Juno III's RRC3 logged metres: its highest sample is the flight card's 3213 m. The same file
    written in feet (as an RRC3 set to feet writes it) reads as the same flight."""
    metres = load_log(FLEET / "juno3" / "cots_altimeter.csv")
    assert metres.raw_apogee()[1] == pytest.approx(3213.0, abs=1.0)
    lines = (FLEET / "juno3" / "cots_altimeter.csv").read_text().splitlines()
    rows = [lines[0]]
    for line in lines[1:]:
        cells = line.split(",")
        cells[1], cells[3] = f"{float(cells[1]) / FT:.3f}", f"{float(cells[3]) / FT:.3f}"
        rows.append(",".join(cells))
    (tmp_path / "feet.csv").write_text("\n".join(rows) + "\n")
    found = identify(tmp_path / "feet.csv")
    assert found.column_map["altitude"]["unit"] == "ft" and found.column_map["velocity"]["unit"] == "ft/s"
    feet = load_log(tmp_path / "feet.csv")
    assert feet.raw_apogee()[1] == pytest.approx(metres.raw_apogee()[1], abs=0.01)
    assert feet.velocity.max() == pytest.approx(metres.velocity.max(), abs=0.01)


def test_andromeda_is_read_in_metres_from_the_column_that_says_so():
    """Its file has alt(ft) and alt(m), vz(ft/s) and vz(m/s): the metres are taken, and agree with
    the feet."""
    log = load_log(FLEET / "andromeda" / "flight_data.csv")
    feet = np.genfromtxt(FLEET / "andromeda" / "flight_data.csv", delimiter=",", names=True)
    assert log.altitude.max() == pytest.approx(feet["altft"].max() * FT, rel=1e-3)
    assert log.velocity.max() == pytest.approx(feet["vzfts"].max() * FT, rel=1e-3)


@pytest.fixture(scope="module")
def simulated():
    from rocket_sim import default_rocket_path, fly, load_rocket
    from rocket_sim.core.atmosphere import Atmosphere, Profile
    z = np.array([0.0, 500.0, 2000.0, 5000.0])
    return log_from_result(fly(load_rocket(default_rocket_path()), Atmosphere(0.0, Profile(z, [6.0, 7.0, 8.0, 10.0],
                                                                                           [0.0] * 4))))


def test_an_eggtimer_download_reads_in_its_units(simulated, tmp_path):
    """T in ms, altitudes in feet, velocities in ft/s, as the Eggtimer manual shows the download."""
    t = np.arange(0.0, simulated.baro_time[-1], 0.05)
    z = np.interp(t, simulated.baro_time, simulated.altitude) / FT
    v = np.interp(t, simulated.velocity_time, simulated.velocity) / FT
    rows = ["T,Alt,Veloc,FAlt,FVeloc,FVeloc2,LDA,LowV,Apogee,N-O,Drogue,Main"]
    rows += [f"{1000 * a:.0f},{b:.0f},{c:.0f},{b:.2f},{c:.2f},{c:.2f},0,0,0,0,0,0" for a, b, c in zip(t, z, v)]
    (tmp_path / "egg.csv").write_text("\n".join(rows) + "\n")
    log = load_log(tmp_path / "egg.csv")
    assert identify(tmp_path / "egg.csv").format == "eggtimer"
    assert log.apogee()[1] == pytest.approx(simulated.apogee()[1], abs=1.0)
    assert log.velocity.max() == pytest.approx(simulated.velocity.max(), rel=2e-3)


def test_an_altos_telemega_export_brings_its_gnss_track(simulated, tmp_path):
    header = ("#version,serial,flight,call,time,clock,rssi,lqi,state,state_name,acceleration,pressure,altitude,height,"
              "speed,temperature,battery_voltage,drogue_voltage,main_voltage,connected,locked,nsat,latitude,longitude,"
              "altitude")
    rows = [header]
    for k, (t, a, p, h, v) in enumerate(zip(simulated.accel_time[::20], simulated.specific_force[::20, 2],
                                            simulated.pressure[::20], simulated.altitude[::20],
                                            simulated.velocity[::20])):
        lat = 32.94 + 1e-6 * k
        rows.append(f"6,1,3,N0CALL,{t:.3f},{t:.2f},0,0,3,boost,{a - G0:.3f},{p:.2f},{h + 1400:.2f},{h:.3f},{v:.2f},21,"
                    f"3.9,3.8,3.8,1,1,9,{lat:.7f},-106.91,{h + 1400:.1f}")
    (tmp_path / "telemega.csv").write_text("\n".join(rows) + "\n")
    found = identify(tmp_path / "telemega.csv")
    assert found.format == "altos" and found.gnss
    log = load_log(tmp_path / "telemega.csv")
    assert log.gnss is not None and log.ground_track is not None
    assert log.landing[1] == pytest.approx((len(rows) - 2) * 1e-6 * 110900, rel=0.01)  # north of the pad, m


def _cli(*argv, cwd=None):
    return subprocess.run([sys.executable, "-m", "rocket_sim.cli", *map(str, argv)], capture_output=True, text=True,
                          timeout=300, cwd=cwd)


def test_logs_identify_writes_a_map_that_reads_the_log_as_recognised(tmp_path):
    path = FLEET / "juno3" / "cots_altimeter.csv"
    out = _cli("logs", "identify", path, "-o", tmp_path / "juno.yaml")
    assert out.returncode == 0, out.stderr
    assert "Missile Works RRC3" in out.stdout and "'altitude' above the pad, metres" in out.stdout
    mapped, recognised = load_log(path, columns=tmp_path / "juno.yaml"), load_log(path)
    np.testing.assert_array_equal(mapped.altitude, recognised.altitude)
    np.testing.assert_array_equal(mapped.velocity, recognised.velocity)
    said = json.loads(_cli("logs", "identify", FLEET / "erebus" / "flight_data_filtered.csv", "--json").stdout)
    assert said["format"] == "plain" and "metres assumed" in said["assumed"][0]


def test_logs_identify_refuses_what_it_does_not_know_in_one_line(tmp_path):
    (tmp_path / "x.csv").write_text("a,b\n1,2\n3,4\n")
    out = _cli("logs", "identify", tmp_path / "x.csv")
    assert out.returncode == 2 and "unrecognised log format (columns: a, b)" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_the_altitude_rate_is_exact_for_a_parabola_sampled_unevenly():
    rng = np.random.default_rng(11)
    t = np.sort(rng.uniform(0.0, 10.0, 300))
    z = 3.0 + 40.0 * t + 0.5 * 25.0 * t**2
    np.testing.assert_allclose(altitude_rate(t, z), 40.0 + 25.0 * t, rtol=1e-9)


def test_velocity_from_andromeda_s_uneven_altitude_agrees_with_its_own_velocity(tmp_path):
    """Andromeda's log mixes 0.05 s and 0.5 s steps and records its own velocity (a noisy difference of
    its altitude: single samples reach 324 m/s). Its altitude alone (velocity columns removed) gives a
    rate of climb within 5 m/s RMS of that velocity averaged over the same 0.5 s, and a maximum within
    2 % of the average's (the median-step smoothing this replaces gave 1678 m/s)."""
    data = np.genfromtxt(FLEET / "andromeda" / "flight_data.csv", delimiter=",", names=True)
    (tmp_path / "alt.csv").write_text("t,alt_m\n" + "".join(f"{a},{b}\n" for a, b in zip(data["ts"], data["altm"])))
    log = load_log(tmp_path / "alt.csv")
    assert log.velocity is None
    t, v, source = speed_history(log, 0.0)
    recorded = np.array([data["vzms"][np.abs(data["ts"] - x) <= 0.25].mean() for x in t])
    assert source.startswith("altitude rate")
    assert np.sqrt(np.mean((v - recorded) ** 2)) < 5.0
    assert v.max() == pytest.approx(recorded.max(), rel=0.02)


def test_an_ejection_spike_does_not_set_the_apogee(tmp_path):
    """A 50 ms spike of 80 m just after Erebus's apogee: the 0.5 s median's apogee stays where it was,
    the highest sample (reported beside it) is the spike."""
    lines = (FLEET / "erebus" / "flight_data_filtered.csv").read_text().splitlines()
    clean = load_log(FLEET / "erebus" / "flight_data_filtered.csv", columns=FLEET / "erebus" / "log_columns.yaml")
    t_top, z_top = clean.apogee()
    k = 1 + int(np.searchsorted(clean.baro_time, t_top + 1.0))
    alt, t = lines[k].split(",")
    lines[k] = f"{float(alt) + 80.0},{t}"
    (tmp_path / "spiked.csv").write_text("\n".join(lines) + "\n")
    spiked = load_log(tmp_path / "spiked.csv", columns=FLEET / "erebus" / "log_columns.yaml")
    assert spiked.apogee()[1] == pytest.approx(z_top, abs=0.5)
    assert spiked.raw_apogee()[1] > z_top + 60.0


def test_corrupt_last_rows_are_dropped_with_one_warning_each_channel():
    """Juno III's RRC3 file ends in two corrupt rows (10700.59 m then -2490.5 m, 7216 then -5346 m/s)."""
    log = load_log(FLEET / "juno3" / "cots_altimeter.csv")
    said = [w for w in log.warnings if "no rocket could reach" in w]
    assert said == ["altitude: 2 samples no rocket could reach dropped (t = 30.45, 30.5 s)",
                    "velocity: 2 samples no rocket could reach dropped (t = 30.45, 30.5 s)"]
    assert log.altitude.max() < 3300.0 and log.velocity.max() == pytest.approx(268.761)


def test_a_time_that_loops_is_dropped_not_the_whole_file(tmp_path):
    """The first second of Erebus's log written six times over (a logger whose time loops): the loops
    are dropped with one warning saying how many rows and where, and the flight reads as before."""
    lines = (FLEET / "erebus" / "flight_data_filtered.csv").read_text().splitlines()
    looped = [lines[0]] + lines[1:21] * 5 + lines[1:]
    (tmp_path / "looped.csv").write_text("\n".join(looped) + "\n")
    cmap = FLEET / "erebus" / "log_columns.yaml"
    log, clean = load_log(tmp_path / "looped.csv", columns=cmap), load_log(FLEET / "erebus" / "flight_data_filtered.csv",
                                                                           columns=cmap)
    said = [w for w in log.warnings if "time does not advance" in w]
    assert said == ["altitude: 100 rows whose time does not advance dropped (the first at t = 0 s, after 0.95 s)"]
    np.testing.assert_array_equal(log.baro_time, clean.baro_time)
    np.testing.assert_array_equal(log.altitude, clean.altitude)


def test_a_flat_quantised_lateral_channel_is_no_oscillation(simulated):
    """Lateral axes reading 0.00 to 0.08 m/s² in steps of 0.02 (a board's resolution): no fit."""
    import copy
    measured = copy.deepcopy(simulated)
    rng = np.random.default_rng(5)
    measured.specific_force[:, 0] = 0.02 * rng.integers(0, 5, measured.accel_time.size)
    figures = compare(measured, simulated)
    assert "lateral_amplitude_measured_mps2" not in figures
    assert "no measured lateral oscillation" in figures["lateral_note"]
    assert figures["lateral_frequency_simulated_hz"] > 0.5  # the simulated weathercocking still fitted


def _png_size(path):
    import matplotlib.image
    return matplotlib.image.imread(path).shape[:2]


COMPARE_OUT = [
    ("altitude only", FLEET / "andromeda" / "flight_data.csv", FLEET / "andromeda" / "andromeda.yaml", [], 1),
    ("both", FLIGHTS / "ndrt_2020" / "raven_flight_data.csv", DATA / "rockets" / "ndrt_2020.yaml", [], 2),
    ("GNSS", FLEET / "hedy" / "filtered_data_10hz.csv", FLEET / "hedy" / "hedy.yaml",
     ["--gnss", FLEET / "hedy" / "gnssInfo.csv"], 2),
]


@pytest.mark.parametrize("kind, log, sim, extra, panels", COMPARE_OUT, ids=[c[0] for c in COMPARE_OUT])
def test_compare_out_plots_every_kind_of_real_log(tmp_path, kind, log, sim, extra, panels):
    out = _cli("compare", log, "--sim", sim, "--out", tmp_path, *extra)
    assert out.returncode == 0, out.stderr
    height, width = _png_size(tmp_path / "altitude_and_axial.png")
    assert height == 440 * panels and width == 880
    assert json.loads((tmp_path / "comparison.json").read_text())["time_shift_s"] is not None
    if kind == "GNSS":
        assert _png_size(tmp_path / "ground_tracks.png")[0] > 100


def test_compare_out_plots_an_accelerometer_only_log(tmp_path):
    """Hedy's CATS imu without its barometer beside it: aligned on the boost, no altitude figures."""
    (tmp_path / "cats_imu.csv").write_bytes((FLIGHTS / "hedy_2025" / "cats_imu.csv").read_bytes())
    out = _cli("compare", tmp_path / "cats_imu.csv", "--sim", FLEET / "hedy" / "hedy.yaml", "--out", tmp_path / "out",
               "--json")
    assert out.returncode == 0, out.stderr
    figures = json.loads(out.stdout)
    assert figures["alignment"] == "axial specific force" and "apogee_measured_m" not in figures
    assert figures["max_velocity_measured_mps"] == pytest.approx(figures["max_velocity_simulated_mps"], rel=0.25)
    assert _png_size(tmp_path / "out" / "altitude_and_axial.png") == (440, 880)
    # Its lateral axes: the weathercocking figure (the paper's Figure 17), in the window compare chose.
    assert figures["weathercock_window_s"][1] == 2.0
    assert _png_size(tmp_path / "out" / "lateral_weathercocking.png") == (440, 880)


BAD_MAPS = [
    ("velocty: {column: v}\n", "velocty: unknown channel"),
    ("- a\n", "expected a mapping of channels"),
    ("altitude: 5\n", "altitude: expected a mapping of"),
    ("altitude: {column: 5}\n", "altitude.column: expected text, got 5"),
    ("accel: {z: {column: a, axis: up}}\n", "accel.z.axis: expected +x, -x"),
    ("altitude: {column: a, scale: .nan}\n", "altitude.scale: expected a finite number, got nan"),
    ("altitude: {column: a, colour: red}\n", "altitude.colour: unknown key"),
    ("repeated_times: first\n", "repeated_times: expected 'last'"),
]


@pytest.mark.parametrize("text, message", BAD_MAPS, ids=[m for _, m in BAD_MAPS])
def test_a_column_map_s_every_key_is_checked(tmp_path, text, message):
    """A misspelt channel or key would be read as absent without a word."""
    from rocket_sim.io.logs.columns import load_column_map
    (tmp_path / "map.yaml").write_text(text)
    with pytest.raises(InputError, match=f"map.yaml: {message}".replace("(", r"\(").replace("+", r"\+")):
        load_column_map(tmp_path / "map.yaml")
