# A two-stage example (not a flown rocket): the paper's L730 rocket as the upper stage on a 98 mm
# booster with a Cesaroni L1395. The three configurations of the paper's Figure 8 are given in full:
# the complete stack at the top level, then `stages.upper` and `stages.booster`.
#
# Estimates (same method as paper_l730.yaml, Barrowman, reference diameter 98 mm for the stack):
# - Booster airframe: 98 mm GRP, 0.90 m, 2.2 kg at 0.45 m from its top, 4 fins root 0.22 m, tip 0.08 m,
#   span 0.11 m, sweep 0.14 m; L1395 flush with its tail. Upper stage as paper_l730.yaml, loaded
#   5.927 kg at 1.714 m, 2.877 kg m^2 about its CM.
# - Stack without the booster motor: 8.127 kg at 2.076 m, i_xx 5.889 kg m^2, i_zz 0.0116 kg m^2.
#   Barrowman (98 mm reference): nose 1.203 at 0.177 m, 76->98 mm shoulder 0.797 at 2.626 m, upper fins
#   5.574 at 2.500 m, booster fins 11.342 at 3.379 m: C_N_alpha 18.92, X_cp 2.885 m.
# - Booster after separation (its own nose-tip frame = its top): fins 11.342 at 0.779 m; a blunt
#   front face makes C_A about 1.0. C_R = 4 x 4.34 alpha_f at r_f 0.095 m.
name: two_stage_example
scenario: two_stage
motor:
  file: ../motors/Cesaroni_4895L1395-P.eng
  position: 2.879
mass:
  dry: {mass: 8.127, x_cm: 2.076, i_xx: 5.889, i_zz: 0.0116}
geometry: {x_rb: 3.5, diameter: 0.098, x_f: 3.379, r_f: 0.095, x_accel: 0.90}
aerodynamics:
  c_a:
    mach:   [0.0,  0.6,  0.8,  0.9,  1.0,  1.1,  1.2,  1.5,  2.0]
    values: [0.40, 0.40, 0.42, 0.48, 0.62, 0.66, 0.62, 0.54, 0.46]
  c_n_alpha: 18.92
  x_cp: 2.885
  c_r_alpha_f: 17.3
launch:
  tower: {length: 5.0, elevation_deg: 88.0, azimuth_deg: 45.0}
  site: {latitude: 52.4, longitude: -4.05, altitude: 0.0}
stages:
  separation_time: 3.8
  upper_ignition_delay: 0.5
  upper:
    name: upper
    motor: {file: ../motors/Cesaroni_2765L730-P.eng, position: 1.951}
    mass:
      dry: {mass: 3.68, x_cm: 1.372, i_xx: 1.66, i_zz: 0.0055}
    geometry: {x_rb: 2.6, diameter: 0.076, x_f: 2.500, r_f: 0.070, x_accel: 0.90}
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
    recovery:
      parachutes:
        - {name: drogue, c_d: 1.0, area: 0.065, deploy: apogee, body_cda: 0.0}
        - {name: main, c_d: 1.4, diameter: 1.22, deploy: {altitude: 300.0}}
  booster:
    name: booster
    motor: {file: ../motors/Cesaroni_4895L1395-P.eng, position: 0.279}
    mass:
      dry: {mass: 2.2, x_cm: 0.45, i_xx: 0.149, i_zz: 0.0053}
    geometry: {x_rb: 0.9, diameter: 0.098, x_f: 0.779, r_f: 0.095, x_accel: 0.45}
    aerodynamics:
      c_a: 1.0
      c_n_alpha: 11.34
      x_cp: 0.779
      c_r_alpha_f: 17.3
    recovery:
      parachutes:
        - {name: booster_chute, c_d: 1.3, diameter: 0.9, deploy: apogee, delay: 1.0}
