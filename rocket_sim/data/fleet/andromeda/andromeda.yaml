# Andromeda (Aristotle Space and Aeronautics Team), EuRoC 2022, solid; flown 2022-10-14 around 14:00
# local time (13:00 UTC). Read off RocketPy's published notebook for this flight (MIT licence,
# ../LICENSE-RocketPy-MIT.txt). The notebook's coordinates run from tail to nose (r, 0 at the tail);
# here they are from the nose tip, aft positive: x = 2.4996 - r.
#
# As the notebook gives them:
# - Dry mass (motor case included: the notebook's motor dry mass is 0) 20.9767 kg at r = 1.3998
#   (x 1.0998), inertia 11.249 / 0.12377 kg m^2; radius 0.07535 m; no tail cone.
# - Von Karman nose 0.3 m; three trapezoidal fins, root 0.23 m, tip 0.11 m, span 0.185 m, root leading
#   edge at r = 0.3546 (x 2.145), swept by root - tip (RocketPy's default).
# - Motor: the team's own static-fire curve of its Cesaroni M2020 (thrust_curve.csv, 3.76 s); one grain,
#   outer radius 37.5 mm, core 18.75 mm, 0.893 m long, 1468.9 kg/m^3: 4.346 kg, centred 0.5614 m forward
#   of the nozzle (at the tail, r = 0). This project's solid motor puts it at mid-length: 1.1228 m long.
# - Drag: the team's curve (its Mach numbers out of order: sorted on reading), power on and off alike.
# - Recovery: the notebook plans a drogue (C_D S 0.847 m^2) at apogee and the main (8.363 m^2) at 500 m.
#   The log falls at 7-9 m/s from apogee down (3,440 m to where it ends, 694 m at 323 s): the main
#   opened at apogee, and that is what is flown (whether the drogue opened too, the log cannot tell).
# - Rail 12 m, inclination 84 deg, heading 133 deg; site 39.388692 N, 8.287814 W, 160 m; ERA5 of the
#   EuRoC 2022 launch windows.
name: andromeda
motor:
  file: thrust_curve.csv
  name: M2020 (team's static fire)
  propellant_mass: 4.346
  total_mass: 4.346
  length: 1.1228
  diameter: 0.075
  position: 1.3768
components:
  - {type: nose_cone, name: nose, shape: von_karman, length: 0.3, radius: 0.07535}
  - {type: body_tube, name: body, length: 2.1996, radius: 0.07535}
  - {type: fins, name: fins, count: 3, root_chord: 0.23, tip_chord: 0.11, span: 0.185, sweep: 0.12,
     position: 2.145, body_radius: 0.07535}
mass:
  dry: {mass: 20.9767, x_cm: 1.0998, i_xx: 11.249, i_zz: 0.12377}
drag: {file: drag_coefficient.csv}
recovery:
  parachutes:
    - {name: main, c_d: 1.0, area: 8.363, deploy: apogee}
launch:
  tower: {length: 12.0, elevation_deg: 84.0, azimuth_deg: 133.0}
  site: {latitude: 39.388692, longitude: -8.287814, altitude: 160.0}
  time: 2022-10-14T13:00:00Z
  weather: ../weather/euroc_2022_all_windows.nc
