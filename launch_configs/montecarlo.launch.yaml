# Weather and Monte Carlo servers; send goals to /run_montecarlo (rocket_sim_msgs/action/RunMonteCarlo).
launch:
- arg: {name: rocket, default: ""}
- node:
    pkg: rocket_sim
    exec: weather
    name: weather
    param:
    - {from: "$(find-pkg-share rocket_sim)/launch_configs/params/weather.yaml"}
- node:
    pkg: rocket_sim
    exec: montecarlo
    name: montecarlo
    param:
    - {name: rocket, value: "$(var rocket)"}
    - {name: max_flights, value: 20000}
