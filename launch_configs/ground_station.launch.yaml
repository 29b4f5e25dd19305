# The ground station: the live landing prediction from the telemetry on the ROS graph (flight_sim's,
# or a real flight's replayed by avionics_replay), served to Foxglove over its WebSocket protocol by
# the foxglove-sdk package. Open ws://127.0.0.1:8765 in Foxglove and import
# launch_configs/foxglove/ground_station.json as the layout.
#   On a ROS 2 Jazzy install:  ros2 launch rocket_sim ground_station.launch.yaml
#     (with foxglove_bridge instead of the ground_station node, the same layout shows the ROS topics)
#   Here (no ros2 launch):     rocket-sim launch launch_configs/ground_station.launch.yaml
#   Then, for a flight to watch: flight_sim --ros-args -p real_time_factor:=1.0
#     or avionics_replay --ros-args -p log:=LOG -p gnss:=TRACK (with rocket:=ITS_DESCRIPTION here)
launch:
- arg: {name: rocket, default: ""}
- arg: {name: forecast, default: ""}
- arg: {name: rate, default: "1.0"}
- arg: {name: port, default: "8765"}
- node:
    pkg: rocket_sim
    exec: landing_predictor
    name: landing_predictor
    param:
    - {name: rocket, value: "$(var rocket)"}
    - {name: forecast, value: "$(var forecast)"}
    - {name: rate, value: "$(var rate)"}
- node:
    pkg: rocket_sim
    exec: ground_station
    name: ground_station
    param:
    - {name: port, value: "$(var port)"}
