"""Atmosphere, tables and mass properties against their libraries and closed forms."""
import math
import re
from pathlib import Path

import numpy as np
import pytest
from fluids.atmosphere import ATMOSPHERE_1976
from scipy.integrate import solve_ivp

from rocket_sim.core.atmosphere import Atmosphere, Profile, launch_day_isa
from rocket_sim.core.constants import dynamic_viscosity
from rocket_sim.core.motor import DryMass, Motor, mass_properties
from rocket_sim.core.tables import ColumnTable, Table, TableError


def test_standard_atmosphere_matches_the_library():
    air = Atmosphere(site_altitude=150.0)
    for z in np.random.default_rng(0).uniform(0, 30000, 50):
        rho, temperature, pressure, *wind = air(z)
        ref = ATMOSPHERE_1976(z + 150.0)
        assert (rho, temperature, pressure) == pytest.approx((ref.rho, ref.T, ref.P), rel=2e-6)
        assert wind == [0.0, 0.0, 0.0]


def test_profile_overrides_inside_and_keeps_its_deviation_outside():
    z = np.array([0.0, 1000.0, 2000.0])
    t_std = np.array([ATMOSPHERE_1976(h).T for h in z])
    profile = Profile(z, [1.0, 5.0, 9.0], [0.0, -2.0, -4.0], temperature=t_std + 10.0)
    air = Atmosphere(0.0, profile)
    rho, temperature, pressure, east, north, up = air(1500.0)
    assert (east, north, up) == pytest.approx((7.0, -3.0, 0.0))
    assert temperature == pytest.approx(np.interp(1500.0, z, t_std + 10.0))
    assert rho == pytest.approx(pressure / (287.0 * temperature))
    above = air(5000.0)
    assert above[1] == pytest.approx(ATMOSPHERE_1976(5000.0).T + 10.0, rel=1e-6)
    assert above[3:5] == pytest.approx([9.0, -4.0])


def test_launch_day_isa_is_hydrostatic_from_the_launch_conditions():
    """OpenRocket's extended ISA against scipy's integration of dp/dz = -g p / (R T(z)), T linear from
    the launch value to 216.65 K at 11 km, then the standard's layers."""
    site, t0, p0 = 1400.0, 305.0, 86000.0
    z = np.linspace(site, 45000.0, 400)
    t, p = launch_day_isa(z, site, t0, p0)

    def temperature(h):
        return np.interp(h, [site, 11000.0, 20000.0, 32000.0, 47000.0], [t0, 216.65, 216.65, 228.65, 270.65])

    column = solve_ivp(lambda h, y: -9.80665 * y / (287.053 * temperature(h)), (site, 45000.0), [p0], t_eval=z,
                       rtol=1e-11, atol=1e-9, max_step=50.0)
    assert t == pytest.approx(temperature(z), abs=1e-9)
    assert p == pytest.approx(column.y[0], rel=1e-6)
    assert launch_day_isa(np.array([site - 500.0]), site, t0, p0) == (pytest.approx([t0]), pytest.approx([p0]))
    # From the standard's sea level it is the ISA, to the 0.3 % by which geometric altitude (OpenRocket's
    # layers) differs from the 1976 standard's geopotential at 11 km.
    h = np.linspace(0.0, 11000.0, 23)
    t_isa, p_isa = launch_day_isa(h, 0.0, 288.15, 101325.0)
    assert p_isa == pytest.approx([ATMOSPHERE_1976(float(x)).P for x in h], rel=3.5e-3)
    with pytest.raises(ValueError, match="below 11 km"):
        launch_day_isa(h, 12000.0, 288.15, 101325.0)


def test_sutherland_viscosity_at_its_reference():
    assert dynamic_viscosity(291.15) == pytest.approx(1.827e-5)
    # The paper's constants (C = 120 K at 291.15 K) against the 1976 standard's (C = 110.4 K): close, not equal.
    assert dynamic_viscosity(288.15) == pytest.approx(ATMOSPHERE_1976(0.0).mu, rel=0.02)


def test_multilinear_table_is_exact_for_linear_functions_and_clamps():
    re, alpha, mach = np.array([1e5, 1e6, 1e7]), np.array([0.0, 0.1, 0.3]), np.array([0.0, 0.5, 1.0, 2.0])
    R, A, M = np.meshgrid(re, alpha, mach, indexing="ij")
    table = Table({"re": re, "alpha": alpha, "mach": mach}, 1e-7 * R + 2 * A - 0.5 * M + 0.3)
    rng = np.random.default_rng(1)
    for _ in range(50):
        p = {"re": rng.uniform(1e5, 1e7), "alpha": rng.uniform(0, 0.3), "mach": rng.uniform(0, 2)}
        assert table(p) == pytest.approx(1e-7 * p["re"] + 2 * p["alpha"] - 0.5 * p["mach"] + 0.3, rel=1e-12)
    assert table({"re": 1e9, "alpha": -1.0, "mach": 5.0}) == pytest.approx(1e-7 * 1e7 + 0 - 1.0 + 0.3)
    with pytest.raises(TableError, match="axis 'mach' must be strictly increasing"):
        Table({"mach": [0.0, 0.0]}, [1.0, 2.0])


@pytest.mark.parametrize("axes", [("mach",), ("alpha", "mach"), ("re", "alpha", "mach")])
def test_the_three_interpolations_of_a_table_agree(axes):
    """Table(point), Table.many and the kernel's table_value on the packed table: one multilinear
    interpolation, the same values inside, at the nodes and clamped outside (a nonlinear function, so
    that an interpolation that differed in its weights would show)."""
    from rocket_sim.core.tables import VARIABLES, Packer, table_value
    grids = {"re": np.array([1e5, 1e6, 1e7]), "alpha": np.array([0.0, 0.05, 0.1, 0.3, 1.0]),
             "mach": np.array([0.0, 0.3, 0.8, 1.2, 2.0])}
    mesh = np.meshgrid(*(grids[a] for a in axes), indexing="ij")
    table = Table({a: grids[a] for a in axes}, np.sin(sum((k + 1) * m / m.max() for k, m in enumerate(mesh))))
    packer = Packer()
    k = packer.table(table)
    floats, headers = packer.arrays()
    rng = np.random.default_rng(4)
    n = 200
    points = {a: rng.uniform(grids[a][0] - 0.2 * np.ptp(grids[a]), grids[a][-1] + 0.2 * np.ptp(grids[a]), n)
              for a in axes}
    points[axes[0]][:len(grids[axes[0]])] = grids[axes[0]]  # the nodes themselves
    many = table.many(points)
    for i in range(n):
        one = {a: points[a][i] for a in axes}
        kernel = table_value(floats, headers, k, np.array([one.get(v, 0.0) for v in VARIABLES]))
        assert table(one) == pytest.approx(many[i], abs=1e-12) and kernel == pytest.approx(many[i], abs=1e-12)


def test_column_table_slopes():
    table = ColumnTable([0.0, 1.0, 3.0], {"a": [0.0, 2.0, 6.0]})
    assert table(2.0) == ([4.0], [2.0])
    assert table(5.0) == ([6.0], [0.0])
    values, slopes = table.many(np.array([-1.0, 0.5, 2.0, 5.0]))  # the batch engine's lookup agrees
    assert values[:, 0].tolist() == [0.0, 1.0, 4.0, 6.0] and slopes[:, 0].tolist() == [0.0, 2.0, 2.0, 0.0]


def test_burning_rear_motor_moves_cm_forward_and_matches_closed_forms():
    t = np.linspace(0, 2, 21)
    motor = Motor("m", t, np.full(21, 500.0), propellant_mass=1.0, total_mass=1.6, length=0.5, diameter=0.05)
    dry = DryMass(mass=4.0, x_cm=1.0, i_xx=2.0, i_zz=0.01)
    table = mass_properties(dry, motor, motor_position=1.5)
    x_cm = table.column("x_cm")
    assert np.all(np.diff(x_cm) <= 1e-15) and x_cm[-1] < x_cm[0]
    # Loaded: 5.6 kg with the motor's centre at 1.75 m; parallel axes plus the motor's own inertia, a
    # 0.6 kg thin case and a 1 kg grain (1750 kg/m^3) hollow from its core, r^2 = R^2 - m / (rho pi L).
    (mass, xc, ixx, iyy, izz, c_da), _ = table(0.0)
    assert mass == pytest.approx(5.6)
    assert xc == pytest.approx((4.0 * 1.0 + 1.6 * 1.75) / 5.6)
    r2, core2 = 0.025**2, 0.025**2 - 1.0 / (1750.0 * math.pi * 0.5)
    own = 0.6 * (r2 / 2 + 0.5**2 / 12) + 1.0 * ((r2 + core2) / 4 + 0.5**2 / 12)
    assert ixx == pytest.approx(2.0 + 4.0 * (1.0 - xc) ** 2 + 1.6 * (1.75 - xc) ** 2 + own)
    assert izz == pytest.approx(0.01 + 0.6 * r2 + 1.0 * (r2 + core2) / 2)
    # Jet damping: m_dot (x_nozzle - x_cm)^2 with m_dot = 1 kg / 2 s.
    assert c_da == pytest.approx(0.5 * (2.0 - xc) ** 2)
    assert table(1.0)[1][0] == pytest.approx(-0.5, rel=1e-6)


def test_the_grain_burns_from_its_core_and_the_case_is_a_tube():
    """Closed forms: a thin tube m (R^2 / 2 + L^2 / 12) transverse, m R^2 roll; a hollow cylinder
    m ((R^2 + r^2) / 4 + L^2 / 12) and m (R^2 + r^2) / 2, its core r^2 = R^2 - m / (rho pi L)."""
    from rocket_sim.core.motor import motor_inertia
    motor = Motor("m", [0.0, 1.0, 2.0], [100.0, 100.0, 0.0], 1.0, 1.5, 0.5, 0.06, propellant_density=1750.0)
    r2, length = 0.03**2, 0.5
    case_t, case_roll = 0.5 * (r2 / 2 + length**2 / 12), 0.5 * r2
    for left in (1.0, 0.4):
        core2 = r2 - left / (1750.0 * math.pi * length)
        assert 0 < core2 < r2
        transverse, roll = motor_inertia(motor, left)
        assert transverse == pytest.approx(case_t + left * ((r2 + core2) / 4 + length**2 / 12))
        assert roll == pytest.approx(case_roll + left * (r2 + core2) / 2)
    # Burning from the inside: the roll inertia falls more slowly than the mass.
    full, half = motor_inertia(motor, 1.0)[1] - case_roll, motor_inertia(motor, 0.5)[1] - case_roll
    assert half / full > 0.5
    assert motor_inertia(motor, 0.0) == pytest.approx((case_t, case_roll))


def _as_netcdf4(source, target, edit=None):
    """The shipped netCDF 3 ERA5 file rewritten as the data store writes it since 2024: netCDF-4 (HDF5),
    ``valid_time`` in seconds since 1970, ``pressure_level``, the same packed int16 values; ``edit(name,
    data, attrs)`` may change a variable on the way."""
    import h5py
    from scipy.io import netcdf_file
    with netcdf_file(source, "r", mmap=False) as nc, h5py.File(target, "w") as h5:
        for name, var in nc.variables.items():
            data, attrs = np.array(var[:]), dict(var._attributes)
            if name == "time":
                name, data = "valid_time", (data.astype(np.int64) - 613608) * 3600  # 1970-01-01 is hour 613,608
                attrs["units"] = b"seconds since 1970-01-01"
            name = "pressure_level" if name == "level" else name
            if edit is not None:
                data = edit(name, data, attrs)
            ds = h5.create_dataset(name, data=data, compression="gzip")
            for key, value in attrs.items():
                ds.attrs[key] = value


def _fill_winds(name, data, attrs):
    if name == "u":
        data = data.copy()
        data[..., :] = attrs["_FillValue"]
    return data


def _text_scale(name, data, attrs):
    if name == "t":
        attrs["scale_factor"] = b"one"
    return data


def _time_units(name, data, attrs):
    if name == "valid_time":
        attrs["units"] = b"fortnights since 1970-01-01"
    return data


ERA5_DAMAGE = [
    (_fill_winds, "u: has missing values (its fill value, or NaN) at the site and time"),
    (lambda n, d, a: d.ravel()[:37] if n == "z" else d, "z: expected (time, level, latitude, longitude) values"),
    (lambda n, d, a: d[:0] if n == "latitude" else d, "latitude: is empty or holds missing values"),
    (_text_scale, "t: its scale_factor, add_offset or fill value is not a number"),
    (_time_units, "valid_time: time units 'fortnights since 1970-01-01'"),
    (lambda n, d, a: d * 0 if n == "pressure_level" else d, "pressure_level: pressure levels must be positive hPa"),
]


@pytest.mark.parametrize("edit, message", ERA5_DAMAGE)
def test_a_damaged_era5_file_is_one_line_naming_the_variable(tmp_path, edit, message):
    """The data store's files as they break: winds at their fill value (once flown as 0.6 and -6 m/s),
    a geopotential without its axes, no latitudes, a scale factor in words, impossible time units."""
    from datetime import UTC, datetime

    from rocket_sim.io.era5 import load_era5_profile
    from rocket_sim.io.errors import InputError
    source = Path(__file__).resolve().parents[1] / "rocket_sim" / "data" / "flights" / "ndrt_2020" / "era5_weather.nc"
    _as_netcdf4(source, tmp_path / "era5.nc", edit)
    with pytest.raises(InputError, match=re.escape(message)):
        load_era5_profile(tmp_path / "era5.nc", 41.775447, -86.572467, datetime(2020, 2, 23, 16, 30, tzinfo=UTC))


def test_era5_netcdf4_gives_the_profile_of_the_same_data_in_netcdf3(tmp_path):
    from datetime import UTC, datetime

    from rocket_sim.io.era5 import load_era5_profile
    from rocket_sim.io.errors import InputError
    source = Path(__file__).resolve().parents[1] / "rocket_sim" / "data" / "flights" / "ndrt_2020" / "era5_weather.nc"
    _as_netcdf4(source, tmp_path / "era5.nc")
    when = datetime(2020, 2, 23, 16, 30, tzinfo=UTC)
    old, new = (load_era5_profile(p, 41.775447, -86.572467, when) for p in (source, tmp_path / "era5.nc"))
    for key in ("altitude", "wind_east", "wind_north", "temperature", "pressure"):
        assert np.array_equal(getattr(old, key), getattr(new, key)), key
    (tmp_path / "noise.nc").write_bytes(bytes(range(256)) * 4)
    with pytest.raises(InputError, match="noise.nc: not a netCDF file"):
        load_era5_profile(tmp_path / "noise.nc", 41.8, -86.6, when)
