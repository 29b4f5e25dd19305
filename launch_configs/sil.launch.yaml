# Flight software in the loop: flight_sim steps the flight one control period at a time in lockstep
# with the example flight computer (avionics_example), which reads the simulated barometer and
# accelerometer and commands the parachutes (the description's triggers are off) and, with
# target_apogee, the air brakes; the flight is written to a bag at simulation time.
#   On a ROS 2 Jazzy install:  ros2 launch rocket_sim sil.launch.yaml
#   Here (no ros2 launch):     rocket-sim launch launch_configs/sil.launch.yaml
#   Air brakes to 3500 m:      ... rocket:=launch_configs/rockets/paper_l730_air_brakes.yaml target_apogee:=3500.0
launch:
- arg: {name: rocket, default: ""}
- arg: {name: target_apogee, default: "0.0"}
- arg: {name: main_altitude, default: "300.0"}
- arg: {name: bag, default: "bags/sil"}
- node:
    pkg: rocket_sim
    exec: avionics_example
    name: avionics_example
    param:
    - {name: target_apogee, value: "$(var target_apogee)"}
    - {name: main_altitude, value: "$(var main_altitude)"}
- node:
    pkg: rocket_sim
    exec: flight_sim
    name: flight_sim
    on_exit: shutdown
    param:
    - {name: rocket, value: "$(var rocket)"}
    - {name: lockstep, value: true}
    - {name: external_recovery, value: true}
    - {name: bag, value: "$(var bag)"}
    - {name: weather_timeout, value: 0.0}
