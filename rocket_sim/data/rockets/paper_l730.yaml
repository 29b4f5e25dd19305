# The paper's demonstration rocket (Box, Bishop and Hunt, Section 5): 2.6 m long, 76 mm glass-fibre
# body, Cesaroni L730, nose-cone separation at apogee (modelled as a drag device), main at 300 m.
#
# The paper publishes neither masses nor coefficients. Everything below is an estimate from that
# geometry, made before flying it, and is not fitted to the paper's Table 8:
# - Airframe: 5:1 ogive nose 0.38 m; GRP tube 1.5 mm wall (1850 kg/m^3, 0.66 kg/m) over 2.22 m.
# - Dry mass 3.68 kg: nose 0.35 kg at 0.25 m, tube 1.47 kg at 1.49 m, couplers/bulkheads/motor retention
#   0.45 kg at 1.30 m, four 3 mm GRP fins with fillets 0.36 kg at 2.48 m, avionics bay (R-DAS, 2-axis
#   accelerometer, magnetometer, GPS, miniAlt, batteries) 0.55 kg at 0.90 m, recovery (main, shock
#   cords, piston) 0.50 kg at 1.60 m. Sum of moments -> x_cm 1.372 m; point masses plus the tube's own
#   m L^2 / 12 -> i_xx 1.66 kg m^2; thin-walled parts -> i_zz 0.0055 kg m^2.
# - Motor: Pro54-6GXL case (54 mm x 649 mm) flush with the tail: forward end at 1.951 m.
# - Fins: 4 trapezoidal, root 0.18 m, tip 0.07 m, span 0.075 m, leading-edge sweep 0.11 m, trailing
#   edge at the tail. Barrowman: nose C_N_alpha 2.0 at 0.177 m (0.466 L); fins 9.27 (interference
#   factor 1.336 included) at 2.500 m; total C_N_alpha 11.27 per rad, X_cp 2.088 m. No compressibility
#   correction (issue 3 computes C_N(alpha, Ma) from geometry).
# - Axial force: turbulent skin friction Cf 0.0025 on 0.60 m^2 of body and 0.095 m^2 of fins (0.35),
#   fin leading edges 0.04, base 0.03 with the motor burning and 0.12 without; transonic wave drag of
#   nose and fins about +0.25 at Mach 1.05-1.1, falling off supersonically.
# - Roll: C_R = N C_N_alpha,1 alpha_f = 4 x 3.47 alpha_f; r_f at the fins' mean aerodynamic chord,
#   0.070 m from the axis. The fins are not canted (eta 0); the Monte Carlo makes eta stochastic.
# - Pitch damping about the CP from the same two normal forces at their own stations:
#   c_mq = -(2 / d^2) (2.0 (0.177 - 2.088)^2 + 9.27 (2.500 - 2.088)^2) = -3074 per unit omega d / (2 V);
#   with the rate at the CP the model adds, 2.5-3.7 times (dry to full) the damping of one force at X_cp.
# - Recovery: after nose-cone separation the rocket and nose tumble on the shock cord; C_D A 0.065 m^2
#   gives about 30 m/s at sea level, the rate typical of such recoveries; it is the airframe's own drag,
#   so its body_cda is 0 (under the main the hanging airframe's is computed, aero/descent.py). Main: 1.22 m canopy, C_D 1.4,
#   about 6 m/s.
# - Launch tower 5 m, vertical (a typical club tower; the paper does not give it). Accelerometer in the
#   avionics bay, 0.90 m from the nose tip.
name: paper_l730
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
