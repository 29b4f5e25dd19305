# The simulation graph: weather serves the forecast, recorder writes the bag, flight_sim flies and
# publishes; the launch ends when flight_sim has published its flight.
#   On a ROS 2 Jazzy install:  ros2 launch rocket_sim sim.launch.yaml real_time_factor:=1.0
#   Here (no ros2 launch):     rocket-sim launch launch_configs/sim.launch.yaml real_time_factor:=1.0
launch:
- arg: {name: rocket, default: ""}
- arg: {name: bag, default: "bags/sim"}
- arg: {name: real_time_factor, default: "1.0"}
- arg: {name: publish_rate, default: "100.0"}
- node:
    pkg: rocket_sim
    exec: weather
    name: weather
    param:
    - {from: "$(find-pkg-share rocket_sim)/launch_configs/params/weather.yaml"}
- node:
    pkg: rocket_sim
    exec: recorder
    name: recorder
    param:
    - {name: bag, value: "$(var bag)"}
    - {name: use_sim_time, value: true}
- node:
    pkg: rocket_sim
    exec: flight_sim
    name: flight_sim
    on_exit: shutdown
    param:
    - {from: "$(find-pkg-share rocket_sim)/launch_configs/params/flight_sim.yaml"}
    - {name: rocket, value: "$(var rocket)"}
    - {name: real_time_factor, value: "$(var real_time_factor)"}
    - {name: publish_rate, value: "$(var publish_rate)"}
    - {name: require_weather, value: true}    # this graph starts weather: fly in its forecast or not at all
