# Halcyon (Aerospace Team Graz), EuRoC 2023, hybrid; flown 2023-10-13 around 14:00 local time
# (13:00 UTC). Read off RocketPy's published notebook for this flight (MIT licence,
# ../LICENSE-RocketPy-MIT.txt). The notebook's coordinates run from tail to nose (r); here they are
# from the nose tip, aft positive: x = 3.556 - r.
#
# As the notebook gives them:
# - Dry mass without motor 14.613 kg at r = 2.344 (x 1.212); transverse inertia 24.56 kg m^2. The
#   notebook's roll inertia, 70.074 kg m^2, cannot be a 152 mm rocket's (a 15 kg tube of that radius
#   has m r^2 = 0.085 kg m^2): read as 0.070 kg m^2, a unit slip.
# - Von Karman nose 0.46 m (tip at r = 3.556); tail from r = 0.254 (x 3.302), 0.254 m long, to a radius
#   of 0.0496 m; four trapezoidal fins, root 0.247 m, tip 0.045 m, span 0.125 m, root leading edge at
#   r = 0.263 (x 3.293), swept by root - tip (RocketPy's default).
# - Motor: the hybrid's 4th hot-fire curve, flown to 5 s (the notebook's burn_time; the file runs to
#   9.8 s), nozzle at r = 0.02 (x 3.536). The notebook's HybridMotor (dry 10.67 kg with its centre
#   0.78 m forward of the nozzle; 4.2 kg of N2O in a tank centred 0.935 m forward, emptied over 5 s;
#   a 1.203 kg fuel grain centred 0.385 m forward) is flown here as this project's solid motor: 5.403 kg
#   of propellant burnt in proportion to the impulse, 16.073 kg in all, its centre at mid-length
#   (a case 1.56 m long puts it 0.78 m forward of the nozzle; the propellant's own centre, 0.81 m,
#   is 3 cm away).
# - Drag: OpenRocket's curves, power on and off. Main C_D S 9.621 m^2 at apogee, 5 s lag (the only
#   parachute).
# - Rail 12 m, inclination 85 deg, heading 90 deg; site 39.388692 N, 8.287814 W, 130 m; ERA5 of the
#   EuRoC 2023 launch windows.
name: halcyon
motor:
  file: engine_Halcyon_4thHotfire.eng
  propellant_mass: 5.403
  total_mass: 16.073
  length: 1.56
  diameter: 0.106
  cut_at: 5.0
  position: 1.976
components:
  - {type: nose_cone, name: nose, shape: von_karman, length: 0.46, radius: 0.0762}
  - {type: body_tube, name: body, length: 2.842, radius: 0.0762}
  - {type: transition, name: tail, position: 3.302, length: 0.254, fore_radius: 0.0762, aft_radius: 0.0496}
  - {type: fins, name: fins, count: 4, root_chord: 0.247, tip_chord: 0.045, span: 0.125, sweep: 0.202,
     position: 3.293, body_radius: 0.0762}
mass:
  dry: {mass: 14.613, x_cm: 1.212, i_xx: 24.56, i_zz: 0.070}
drag: {file: DragCoeffOR_on.csv, file_power_off: DragCoeffOR_off.csv}
recovery:
  parachutes:
    - {name: main, c_d: 1.0, area: 9.621, deploy: apogee, delay: 5.0}
launch:
  tower: {length: 12.0, elevation_deg: 85.0, azimuth_deg: 90.0}
  site: {latitude: 39.388692, longitude: -8.287814, altitude: 130.0}
  time: 2023-10-13T13:00:00Z
  weather: ../weather/euroc_2023_all_windows.nc
