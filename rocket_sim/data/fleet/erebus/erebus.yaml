# Erebus-11 (BME Suborbitals), EuRoC 2022, solid; flown 2022-10-15 around 16:00 local time (15:00 UTC);
# it came down ballistic. Read off RocketPy's published notebook for this flight (MIT licence,
# ../LICENSE-RocketPy-MIT.txt). The notebook's coordinates run from tail to nose; here they are from
# the nose tip, aft positive: x = 2.3841 - r.
#
# As the notebook gives them:
# - Dry mass (motor case included: the notebook's motor dry mass is 0) 5.82 kg at r = 1.192 (x 1.1921),
#   inertia 2.571 / 0.0056233 kg m^2; radius 0.04575 m.
# - Von Karman nose 0.391113 m, tip at r = 2.3841; tail from r = 0.290787 (x 2.093313), 0.079119 m long,
#   to a radius of 0.03575 m (ending at the nozzle, r = 0.211668); four trapezoidal fins, root 0.12 m,
#   tip 0.05 m, span 0.08 m, root leading edge at r = 0.395787 (x 1.988313), swept by root - tip.
# - Motor: Cesaroni Pro54 K (the team's curve thrust_source.csv, 3.657 s); one grain, outer radius
#   27 mm, core 13.5 mm, 0.572 m long, 1196.6 kg/m^3: 1.1757 kg, centred 0.3 m forward of the nozzle
#   (x 1.872432).
# - Drag: the team's curve, power on and off alike.
# - Recovery: none; the notebook flies it without a parachute, as it came down.
# - Rail 12 m, inclination 84 deg, heading 133 deg; site 39.3897 N, 8.2889639 W, 160 m; ERA5 of the
#   EuRoC 2022 launch windows.
name: erebus
motor:
  file: thrust_source.csv
  name: Cesaroni Pro54 K
  propellant_mass: 1.1757
  total_mass: 1.1757
  length: 0.572
  diameter: 0.054
  position: 1.586432
components:
  - {type: nose_cone, name: nose, shape: von_karman, length: 0.391113, radius: 0.04575}
  - {type: body_tube, name: body, length: 1.7022, radius: 0.04575}
  - {type: transition, name: tail, position: 2.093313, length: 0.079119, fore_radius: 0.04575, aft_radius: 0.03575}
  - {type: fins, name: fins, count: 4, root_chord: 0.12, tip_chord: 0.05, span: 0.08, sweep: 0.07,
     position: 1.988313, body_radius: 0.04575}
mass:
  dry: {mass: 5.82, x_cm: 1.1921, i_xx: 2.571, i_zz: 0.0056233}
drag: {file: drag_curve.csv}
recovery:
  parachutes: []
launch:
  tower: {length: 12.0, elevation_deg: 84.0, azimuth_deg: 133.0}
  site: {latitude: 39.3897, longitude: -8.2889639, altitude: 160.0}
  time: 2022-10-15T15:00:00Z
  weather: ../weather/euroc_2022_all_windows.nc
