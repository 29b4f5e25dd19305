# Astra (Faraday Rocketry UPV), EuRoC 2022, solid; flown 2022-10-13 around 16:00 local time (15:00 UTC);
# its recovery failed and it came down ballistic. Read off RocketPy's published notebook for this
# flight (MIT licence, ../LICENSE-RocketPy-MIT.txt). The notebook's coordinates run from tail to nose;
# here they are from the nose tip, aft positive: x = 2.5214 - r.
#
# As the notebook gives them:
# - Dry mass (motor case included: the notebook's motor dry mass is 0) 10.6462 kg at r = 1.3957
#   (x 1.1257), inertia 6.6986 / 0.040824 kg m^2; radius 0.047 m; no tail cone.
# - Von Karman nose 0.27 m, tip at r = 2.5214; four trapezoidal fins, root 0.2 m, tip 0.118 m, span
#   0.117 m, root leading edge at r = 0.9134 (x 1.608), swept by root - tip (RocketPy's default); the
#   body ends at the fins' trailing edge (r = 0.7134, beside the nozzle at r = 0.7146).
# - Motor: Cesaroni L1350 (the .eng curve, 3.284 s); one grain, outer radius 37.5 mm, core 18.75 mm,
#   0.486 m long, 1256.8 kg/m^3: 2.024 kg, centred 0.243 m forward of the nozzle (x 1.5638).
# - Drag: the team's curve (its Mach numbers out of order: sorted on reading), power on and off alike.
# - Recovery: none; the notebook flies it without a parachute, as it came down.
# - Rail 12 m, inclination 84 deg, heading 133 deg; site 39.3897 N, 8.2889639 W, 160 m; ERA5 of the
#   EuRoC 2022 launch windows.
# - Log: flight_data.csv, t (s, whole seconds), alt (m above the pad), lat, lon: a 1 Hz record with
#   fixes to 1e-4 deg; it ends 145 m above the ground at 61 s.
name: astra
motor:
  file: Cesaroni_4263L1350-P.eng
  name: Cesaroni L1350
  propellant_mass: 2.024
  total_mass: 2.024
  length: 0.486
  diameter: 0.075
  position: 1.3208
components:
  - {type: nose_cone, name: nose, shape: von_karman, length: 0.27, radius: 0.047}
  - {type: body_tube, name: body, length: 1.538, radius: 0.047}
  - {type: fins, name: fins, count: 4, root_chord: 0.2, tip_chord: 0.118, span: 0.117, sweep: 0.082,
     position: 1.608, body_radius: 0.047}
mass:
  dry: {mass: 10.6462, x_cm: 1.1257, i_xx: 6.6986, i_zz: 0.040824}
drag: {file: drag_coefficient.csv}
recovery:
  parachutes: []
launch:
  tower: {length: 12.0, elevation_deg: 84.0, azimuth_deg: 133.0}
  site: {latitude: 39.3897, longitude: -8.2889639, altitude: 160.0}
  time: 2022-10-13T15:00:00Z
  weather: ../weather/euroc_2022_all_windows.nc
