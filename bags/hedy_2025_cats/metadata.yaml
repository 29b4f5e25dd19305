rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 245630000000
  starting_time:
    nanoseconds_since_epoch: 0
  message_count: 49129
  topics_with_message_count:
  - topic_metadata:
      name: /imu/data
      type: sensor_msgs/msg/Imu
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 24564
  - topic_metadata:
      name: /pressure
      type: sensor_msgs/msg/FluidPressure
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 24564
  - topic_metadata:
      name: /flight_events
      type: rocket_sim_msgs/msg/FlightEvent
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 1
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - hedy_2025_cats_0.mcap
  files:
  - path: hedy_2025_cats_0.mcap
    starting_time:
      nanoseconds_since_epoch: 0
    duration:
      nanoseconds: 245630000000
    message_count: 49129
  custom_data: {}
  ros_distro: jazzy
