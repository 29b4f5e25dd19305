# Juno III (Projeto Jupiter, University of Sao Paulo), Spaceport America Cup 2023, 10k solid SRAD;
# flown 2023-06-23 around 17:00 local time (23:00 UTC). Read off RocketPy's published notebook for this
# flight (RocketPy's documentation; MIT licence, ../LICENSE-RocketPy-MIT.txt). The notebook's coordinates run from tail to nose with the
# origin at the dry centre of mass; here they are from the nose tip, aft positive: x = 1.477 - r.
#
# As the notebook gives them:
# - Dry mass 24.05 kg at the origin (x 1.477 m), inertia 15.07 / 0.067 kg m^2; radius 0.0655 m.
# - Von Karman nose 0.565 m, tip at r = 1.477; tail from r = -1.226 (x 2.703), 0.068 m long, to a radius
#   of 0.0535 m; four trapezoidal fins, root 0.20 m, tip 0.12 m, span 0.13 m, root leading edge at
#   r = -0.928 (x 2.405), swept by root - tip (RocketPy's default: the trailing edge square to the body).
# - Motor "mandioca": the static-fire curve reshaped to 5.8 s and 8,800 N s (the notebook's
#   reshape_thrust_curve); five grains, outer radius 46.5 mm, core 16 mm, 156 mm tall, 1,748.9 kg/m^3:
#   8.169 kg of propellant, whose centre is 0.611 m forward of the nozzle (r = -1.294); the case is in
#   the dry mass (the notebook's motor dry mass is 1e-11 kg). This project's solid motor puts the
#   propellant at mid-length, so the motor is 1.222 m long, ending at the nozzle (x 2.771).
# - Drag: the RASAero II curve scaled so that C_D(0.6) = 0.38 (the notebook's factor from CFD, 1.0326),
#   power on and off alike.
# - Drogue C_D S 0.885 m^2 at apogee, 0.5 s lag; only the drogue opened (README.txt), so only the
#   drogue is flown.
# - Rail 5.2 m, inclination 85 deg, heading 105 deg; site 32.939377 N, 106.911986 W, 1480 m.
# - Weather: the ERA5 file the notebook names is not published; the 1976 standard atmosphere, no wind.
#   The landing is therefore a test of a windless forecast; the GNSS descent measures the wind.
name: juno3
motor:
  file: mandioca_thrust_curve.csv
  name: mandioca
  propellant_mass: 8.169
  total_mass: 8.169
  length: 1.222
  diameter: 0.093
  reshape: {burn_time: 5.8, total_impulse: 8800.0}
  position: 1.549
components:
  - {type: nose_cone, name: nose, shape: von_karman, length: 0.565, radius: 0.0655}
  - {type: body_tube, name: body, length: 2.138, radius: 0.0655}
  - {type: transition, name: tail, position: 2.703, length: 0.068, fore_radius: 0.0655, aft_radius: 0.0535}
  - {type: fins, name: fins, count: 4, root_chord: 0.20, tip_chord: 0.12, span: 0.130, sweep: 0.08,
     position: 2.405, body_radius: 0.0655}
mass:
  dry: {mass: 24.05, x_cm: 1.477, i_xx: 15.07, i_zz: 0.067}
drag: {file: drag_curve.csv, scale: 1.0326}
recovery:
  parachutes:
    - {name: drogue, c_d: 1.0, area: 0.885, deploy: apogee, delay: 0.5}
launch:
  tower: {length: 5.2, elevation_deg: 85.0, azimuth_deg: 105.0}
  site: {latitude: 32.939377, longitude: -106.911986, altitude: 1480.0}
  time: 2023-06-23T23:00:00Z
