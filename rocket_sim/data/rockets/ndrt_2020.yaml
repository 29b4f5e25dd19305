# NDRT 2020 (University of Notre Dame Rocketry Team), flown 23 Feb 2020, described from the published
# facts in ../flights/ndrt_2020/FACTS.md (as used in RocketPy's validation example; MIT licence, see
# ../flights/ndrt_2020/LICENSE-RocketPy-MIT.txt). The components give the geometry, from which the
# normal force, centre of pressure and roll coefficients are computed; the measured dry mass, centre of
# mass and inertia override the components' sum; the published drag coefficient 0.44 is used with the
# motor burning and not.
#
# Assumptions where the facts are silent:
# - The aft body tube runs from the transition to the nozzle at 3.391 m.
# - Fins are 4.8 mm (3/16 in) thick (used only by the drag estimate, which the published C_D replaces).
# - The motor is a uniform cylinder 0.621 m long (the .eng case length) ending at the nozzle; its
#   propellant's centre of mass is then 0.31 m forward of the nozzle (the facts say 0.35 m).
# - The flight computer sits at the dry centre of mass.
name: ndrt_2020
motor:
  file: ../motors/Cesaroni_4895L1395-P.eng
  position: 2.770              # nozzle at 3.391 m
components:
  - {type: nose_cone, name: nose, shape: tangent_ogive, length: 0.610, radius: 0.1015}
  - {type: body_tube, name: forward body, length: 0.590, radius: 0.1015}
  - {type: transition, name: transition, position: 1.2, length: 0.127, fore_radius: 0.1015, aft_radius: 0.0775}
  - {type: body_tube, name: aft body, length: 2.064, radius: 0.0775}
  - {type: fins, name: fins, count: 4, root_chord: 0.152, tip_chord: 0.0762, span: 0.165, sweep_angle_deg: 13.0,
     position: 3.050, body_radius: 0.0775, thickness: 0.0048}
mass:
  dry: {mass: 18.998, x_cm: 1.3, i_xx: 73.316, i_zz: 0.15982}
drag: {c_d: 0.44}
geometry: {x_accel: 1.3}
recovery:
  parachutes:
    - {name: drogue, c_d: 1.5, diameter: 0.6096, deploy: apogee, delay: 1.0}
    - {name: main, c_d: 2.2, diameter: 3.048, deploy: {altitude: 167.64}, delay: 1.0}
launch:
  tower: {length: 3.353, elevation_deg: 90.0, azimuth_deg: 181.0}
  site: {latitude: 41.775447, longitude: -86.572467, altitude: 206.0}
  time: 2020-02-23T16:00:00Z
  weather: ../flights/ndrt_2020/era5_weather.nc
