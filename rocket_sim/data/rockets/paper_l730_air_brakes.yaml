# The paper's demonstration rocket (paper_l730.yaml, whose notes hold) with air brakes for flight software
# in the loop (flight_sim in_the_loop, avionics_example target_apogee): four blades of 35 x 30 mm at C_D 1.2
# below the avionics bay, 0.0050 m^2 of drag area fully out, opened by an actuator in 0.25 s after a
# 20 ms latency. In a flight without a flight computer they stay closed.
name: paper_l730_air_brakes
motor:
  file: ../motors/Cesaroni_2765L730-P.eng
  position: 1.951
mass:
  dry: {mass: 3.68, x_cm: 1.372, i_xx: 1.66, i_zz: 0.0055}
geometry:
  x_rb: 2.6
  diameter: 0.076
  x_f: 2.500
  r_f: 0.070
  eta: 0.0
  x_accel: 0.90
aerodynamics:
  c_a:
    mach:   [0.0,  0.6,  0.8,  0.9,  1.0,  1.1,  1.2,  1.5,  2.0]
    values: [0.42, 0.42, 0.44, 0.50, 0.64, 0.68, 0.64, 0.56, 0.48]
  c_a_power_off:
    mach:   [0.0,  0.6,  0.8,  0.9,  1.0,  1.1,  1.2,  1.5,  2.0]
    values: [0.51, 0.51, 0.53, 0.59, 0.74, 0.77, 0.72, 0.63, 0.54]
  c_n_alpha: 11.27
  x_cp: 2.088
  c_r_alpha_f: 13.9
  c_mq: -3074.0
recovery:
  failure_probability: 0.0
  parachutes:
    - {name: drogue, c_d: 1.0, area: 0.065, deploy: apogee, body_cda: 0.0}
    - {name: main, c_d: 1.4, diameter: 1.22, deploy: {altitude: 300.0}}
launch:
  tower: {length: 5.0, elevation_deg: 90.0, azimuth_deg: 0.0}
  site: {latitude: 52.4, longitude: -4.05, altitude: 0.0}
integration: {rtol: 1.0e-6, atol: 1.0e-6, max_step: 10.0, max_time: 1200.0}
drag_devices:
  - name: air_brakes
    c_d: 1.2
    area: 0.0042
    commanded: {rate: 4.0, latency: 0.02}
