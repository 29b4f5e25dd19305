"""The fleet's inputs: motor curves reshaped and cut as teams' notebooks give them, GNSS tracks in the
formats teams have, and the descriptions of real flights."""
from pathlib import Path

import numpy as np
import pymap3d
import pytest

from rocket_sim.core.motor import Motor
from rocket_sim.io.errors import InputError
from rocket_sim.io.logs.gnss import load_gnss

FLEET = Path(__file__).resolve().parent.parent / "rocket_sim" / "data" / "fleet"


def _motor():
    return Motor("m", np.array([0.0, 1.0, 3.0, 4.0]), np.array([0.0, 1000.0, 1000.0, 0.0]), 2.0, 5.0, 0.8, 0.075)


def test_a_reshaped_curve_burns_for_the_time_and_impulse_given():
    motor = _motor()
    assert (motor.burn_time, motor.total_impulse) == pytest.approx((4.0, 3000.0))
    shaped = motor.reshaped(5.0, 4200.0)
    assert (shaped.burn_time, shaped.total_impulse) == pytest.approx((5.0, 4200.0))
    # The shape is kept: the peak at the same share of the burn.
    assert np.interp(2.5, shaped.time, shaped.thrust) == pytest.approx(1000.0 * 4200.0 / (3000.0 * 1.25))


def test_a_cut_curve_delivers_the_impulse_up_to_the_cut_and_no_thrust_after():
    cut = _motor().cut_at(3.5)
    assert cut.total_impulse == pytest.approx(500.0 + 2000.0 + 0.5 * (1000.0 + 500.0) * 0.5)
    assert np.interp(3.6, cut.time, cut.thrust) == 0.0


def test_a_cots_track_in_feet_with_a_looping_clock_on_the_pad(tmp_path):
    rows = ["time,ALT,HORZV,VERTV,LAT,LON"]
    rows += [f"{t:.1f},4583,0,0,32.9393772,-106.9119857" for _ in range(3) for t in (-0.7, -0.3, 0.0)]
    lat, lon = pymap3d.enu2geodetic(300.0, -400.0, 0.0, 32.9393772, -106.9119857, 0.0)[:2]
    rows += [f"100.0,{4583 + 1000},10,-20,{lat:.7f},{lon:.7f}", "101.0,5583,10,-20,0,0"]
    path = tmp_path / "cots_GNSS.csv"
    path.write_text("\n".join(rows) + "\n")
    track = load_gnss(path)
    assert track.time.tolist() == [-0.7, -0.3, 0.0, 100.0]
    assert track.warnings == ["1 row(s) without a fix skipped", "6 row(s) whose time does not advance skipped"]
    landing = track.landing(launch_time=0.0)
    assert (landing["east_m"], landing["north_m"]) == pytest.approx((300.0, -400.0), abs=0.05)
    assert landing["height_m"] == pytest.approx(1000 * 0.3048) and not landing["on_ground"]


def test_an_altosui_export_s_gnss_block_and_a_track_without_altitude(tmp_path):
    header = "version,serial,flight,call,time,state,altitude,height,connected,locked,nsat,latitude,longitude,altitude"
    rows = [header, "6,1,1,N0CALL,-1.0,pad,1400,0,1,1,9,39.39,-8.29,1401", "6,1,1,N0CALL,50.0,drogue,1400,0,1,1,9,,,",
            "6,1,1,N0CALL,200.0,landed,1401,1,1,1,9,39.391,-8.289,1402"]
    (tmp_path / "altos.csv").write_text("\n".join(rows) + "\n")
    track = load_gnss(tmp_path / "altos.csv")
    assert track.altitude.tolist() == [1401.0, 1402.0] and track.landing(0.0)["on_ground"]
    (tmp_path / "plain.csv").write_text("ts,latitude,longitude,satellites\n-1,39.39,-8.29,9\n200,39.391,-8.289,9\n")
    landing = load_gnss(tmp_path / "plain.csv").landing(0.0, height_at=lambda t: 2.0)
    assert landing["height_m"] == 2.0 and landing["on_ground"]
    assert np.isnan(load_gnss(tmp_path / "plain.csv").landing(0.0)["height_m"])


def test_a_receiver_writing_near_zero_without_a_fix_is_skipped(tmp_path):
    """Astra's log writes -0.0001, -0.0001 where its receiver had no fix: that is not a position 4,400
    km away off Africa."""
    (tmp_path / "astra.csv").write_text("t,alt,lat,lon\n0,0.4,39.3898,-8.29\n4,1029,-0.0001,-0.0001\n"
                                        "61,145,39.3869,-8.2876\n")
    track = load_gnss(tmp_path / "astra.csv")
    assert track.time.tolist() == [0.0, 61.0] and track.warnings == ["1 row(s) without a fix skipped"]
    assert track.altitude is None  # 'alt' is the barometric height above the pad, not the fix's


def test_a_file_that_is_not_a_track_is_refused_in_one_line(tmp_path):
    (tmp_path / "alt.csv").write_text("t,alt\n0,1\n1,2\n")
    with pytest.raises(InputError, match="not a GNSS track: expected columns for the time"):
        load_gnss(tmp_path / "alt.csv")


@pytest.fixture(scope="module")
def fleet_rows():
    from rocket_sim.analysis.fleet import compare_flight, default_fleet_path, flown, load_fleet
    return {flight.name: compare_flight(flight) for flight in flown(load_fleet(default_fleet_path()))}


def test_the_shipped_fleet_flies_near_its_logged_apogees(fleet_rows):
    """Each flight as its team published it: apogee within 10 % of its log (RocketPy's published
    predictions of these flights miss by 1.5-9 %)."""
    assert set(fleet_rows) == {"ndrt_2020", "juno3", "halcyon", "andromeda", "astra", "erebus", "hedy_2025"}
    for row in fleet_rows.values():
        assert abs(row["apogee_error_percent"]) < 10.0, row["flight"]


def test_hedy_s_liquid_motor_flies_to_its_logged_apogee(fleet_rows):
    """Hedy's CATS computer logged 5231.5 m (its FACTS); its motor is a table of the tanks' contents."""
    assert fleet_rows["hedy_2025"]["apogee_error_percent"] == pytest.approx(0.0, abs=2.0)
    assert 20.0 < fleet_rows["hedy_2025"]["descent_drogue_logged_mps"] < 30.0


def test_the_ballistic_euroc_flights_reach_rocketpys_published_apogees(fleet_rows):
    """Astra's and Erebus's notebooks print RocketPy's apogees on the same inputs: 3043.07 m and
    2750.90 m above the pad (their flight cards: 3250 m and 3020 m flown)."""
    assert fleet_rows["astra"]["apogee_simulated_m"] == pytest.approx(3043.07, rel=0.005)
    assert fleet_rows["erebus"]["apogee_simulated_m"] == pytest.approx(2750.90, rel=0.005)
    assert 3200.0 < fleet_rows["astra"]["apogee_logged_m"] < 3260.0
    assert 2980.0 < fleet_rows["erebus"]["apogee_logged_m"] < 3030.0


def test_a_corrupt_row_does_not_set_the_logged_apogee(fleet_rows):
    """Juno III's RRC3 file ends in two corrupt rows (10700.59 m, then -2490.5 m); its flight card
    gives 3213 m."""
    assert 3100.0 < fleet_rows["juno3"]["apogee_logged_m"] < 3213.0


def test_tracks_that_end_in_the_air_are_compared_where_they_end(fleet_rows):
    """The fleet's README: Halcyon's track ends about 600 m above the ground, Juno III's about 350 m."""
    halcyon, juno = fleet_rows["halcyon"], fleet_rows["juno3"]
    assert 550.0 < halcyon["fix_height_m"] < 650.0 and 300.0 < juno["fix_height_m"] < 400.0
    assert not halcyon["fix_on_ground"] and not juno["fix_on_ground"]
    for row in (halcyon, juno):
        miss = np.hypot(row["fix_east_m"] - row["simulated_east_m"], row["fix_north_m"] - row["simulated_north_m"])
        assert row["miss_m"] == pytest.approx(miss)


def test_descent_rates_are_read_from_the_log_or_the_track_where_the_log_ends(fleet_rows):
    """NDRT's Raven saw 24-26 m/s under the drogue; Juno III's RRC3 log ends at 30 s, so its drogue
    rate is the GNSS altitude's."""
    assert 24.0 < fleet_rows["ndrt_2020"]["descent_drogue_logged_mps"] < 26.0
    assert 20.0 < fleet_rows["juno3"]["descent_drogue_logged_mps"] < 30.0
    assert all(np.isfinite(v) for row in fleet_rows.values() for k, v in row.items() if k.startswith("descent_")
               and k.endswith("_mps"))


@pytest.mark.parametrize("text, message", [
    ("flights: 3\n", r"fleet.yaml: flights: expected a list of flights"),
    ("flights:\n  - {rocket: r.yaml}\n", r"fleet.yaml: flights\[0\]: expected \{name, rocket \(or launch\), log, gnss\}"),
    ("flights:\n  - {name: a, launch: {site: {latitude: 95}}}\n",
     r"fleet.yaml: flights\[0\].launch.site.latitude: must be within \[-90, 90\] degrees, got 95"),
    ("flights:\n  - {name: a, rocket: r.yaml, log: x.csv}\n",
     r"fleet.yaml: flights\[0\].log: expected \{file\} \(its format recognised\)"),
    ("flights:\n  - {name: a, rocket: r.yaml, gnss: none.csv}\n", r"fleet.yaml: flights\[0\].gnss: no such file: none.csv"),
])
def test_a_bad_fleet_file_is_named_with_its_key(tmp_path, text, message):
    from rocket_sim.analysis.fleet import load_fleet
    (tmp_path / "r.yaml").write_text("name: r\n")
    (tmp_path / "fleet.yaml").write_text(text)
    with pytest.raises(InputError, match=message):
        load_fleet(tmp_path / "fleet.yaml")


def test_a_track_without_two_fixes_is_refused(tmp_path):
    (tmp_path / "g.csv").write_text("ts,latitude,longitude\n0,0,0\n1,39.39,-8.29\n2,,\n")
    with pytest.raises(InputError, match=r"fewer than two GNSS fixes \(1 of 3 rows\)"):
        load_gnss(tmp_path / "g.csv")


def test_compare_with_a_gnss_track_reports_the_miss_at_the_last_fix(tmp_path):
    """Halcyon's track ends about 600 m up: the miss is taken there, against the simulated position
    at the same time since launch, and the two ground tracks are drawn together."""
    import json
    import subprocess
    import sys
    halcyon = FLEET / "halcyon"
    out = subprocess.run([sys.executable, "-m", "rocket_sim.cli", "compare", str(halcyon / "altimeter_halcyon_10hz.csv"),
                          "--gnss", str(halcyon / "gnss_halcyon.csv"),
                          "--sim", str(halcyon / "halcyon.yaml"), "--json", "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    figures = json.loads(out.stdout)
    track = load_gnss(halcyon / "gnss_halcyon.csv")
    pad = track.time <= 0.0
    east, north, _ = pymap3d.geodetic2enu(track.latitude[-1], track.longitude[-1], 0.0,
                                          np.median(track.latitude[pad]), np.median(track.longitude[pad]), 0.0)
    assert figures["fix_east_north_m"] == pytest.approx([east, north], abs=1.0)
    assert 550.0 < figures["fix_height_m"] < 650.0
    (fe, fn), (se, sn) = figures["fix_east_north_m"], figures["simulated_at_fix_m"]
    assert figures["fix_miss_m"] == pytest.approx(np.hypot(fe - se, fn - sn))
    assert (tmp_path / "ground_tracks.png").stat().st_size > 10000
