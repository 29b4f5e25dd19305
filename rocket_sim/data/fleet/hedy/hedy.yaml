# Hedy (TU Stuttgart), EuRoC 2025, liquid (LOX and ethanol, nitrogen-pressurised); flown 2025-10-12
# around 17:00 local time (16:00 UTC). Read off RocketPy's published notebook for this flight (MIT
# licence, ../LICENSE-RocketPy-MIT.txt). The notebook's coordinates run from tail to nose (r, 0 at the
# tail); here they are from the nose tip, aft positive: x = 3.707 - r.
#
# As the notebook gives them:
# - Dry mass (the motor's too: its dry mass is 0) 17.2 kg at r = 1.813 (x 1.894), inertia 16.8 / 0.0255
#   kg m^2; radius 0.0664 m (132.8 mm).
# - LV-Haack nose 0.461 m (561 mm less its 100 mm cylindrical part), tip at r = 3.707; tail cone from
#   r = 0.245 (x 3.462), 0.245 m long, to a radius of 0.054 m; four fins on the tail cone, the notebook's
#   free-form outline (0, 0), (0.25, -0.012), (0.25, 0.108), (0.195, 0.108) on a body radius of 0.054 m:
#   flown as the trapezoid it nearly is, root 0.25 m, tip 0.055 m, span 0.12 m, leading edge swept
#   0.195 m, root leading edge at r = 0.25 (x 3.457). The root's 12 mm slope along the cone is left out.
# - Motor: the launch thrust curve (hedy_thrust_euroc_launch.csv, 1 s samples) over RocketPy's burn
#   time, and the tanks' contents as a motor table (motor_table.csv; the recipe and its check are
#   tests/test_hedy.py): 5.27 l of ethanol (788 kg/m^3 at 298 K, 30 bar) at 0.45 kg/s and of LOX
#   (1130 kg/m^3 at 93 K, 30 bar; the notebook takes both densities from CoolProp, here from property
#   tables) at 0.56 kg/s: the ethanol runs out first, at 9.23 s, less the 1.4 s hold-down: 7.83 s. Two
#   nitrogen bottles (0.03 kg/s each, into the ullage above each liquid) keep the nitrogen aboard.
#   Tanks (centre forward of the nozzle, height, radius): ethanol 0.852, 0.573, 0.0575 m; LOX 1.960;
#   nitrogen 1.450 and 2.653, 0.235, 0.0465 m; each liquid sits at its tank's aft end. The nozzle is
#   40 mm aft of the tail (x 3.747); the motor runs 2.7705 m forward from it (x 0.9765).
# - Drag: the team's power-on and power-off curves.
# - Recovery: a drogue C_D S 0.5337 m^2 at apogee, 1 s lag; the main "didn't deploy fully", so the
#   notebook flies a second drogue at 450 m with 4 s lag, as here.
# - Rail 11 m, inclination 84 deg, heading 184 deg; site 39.39046 N, 8.28853 W (the notebook asks
#   Open-Elevation for its height; the other EuRoC notebooks give 160 m for the same range); ERA5 of
#   the day (hedy_euroc_2025_weather_data.nc).
name: hedy
motor:
  table: motor_table.csv
  name: Skuld (LOX/ethanol)
  length: 2.7705
  diameter: 0.075
  position: 0.9765
components:
  - {type: nose_cone, name: nose, shape: lv_haack, length: 0.461, radius: 0.0664}
  - {type: body_tube, name: body, length: 3.001, radius: 0.0664}
  - {type: transition, name: tail, position: 3.462, length: 0.245, fore_radius: 0.0664, aft_radius: 0.054}
  - {type: fins, name: fins, count: 4, root_chord: 0.25, tip_chord: 0.055, span: 0.12, sweep: 0.195,
     position: 3.457, body_radius: 0.054}
mass:
  dry: {mass: 17.2, x_cm: 1.894, i_xx: 16.8, i_zz: 0.0255}
drag: {file: hedy_power_on_drag.csv, file_power_off: hedy_power_off_drag.csv}
recovery:
  parachutes:
    - {name: drogue, c_d: 1.0, area: 0.5337, deploy: apogee, delay: 1.0}
    - {name: main, c_d: 1.0, area: 0.5337, deploy: {altitude: 450.0}, delay: 4.0}
launch:
  tower: {length: 11.0, elevation_deg: 84.0, azimuth_deg: 184.0}
  site: {latitude: 39.39046096801758, longitude: -8.288534164428711, altitude: 160.0}
  time: 2025-10-12T16:00:00Z
  weather: ../weather/hedy_euroc_2025_weather_data.nc
