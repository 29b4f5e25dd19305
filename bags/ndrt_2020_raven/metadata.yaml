rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 90945000000
  starting_time:
    nanoseconds_since_epoch: 0
  message_count: 3640
  topics_with_message_count:
  - topic_metadata:
      name: /imu/data
      type: sensor_msgs/msg/Imu
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 1819
  - topic_metadata:
      name: /altitude
      type: std_msgs/msg/Float64
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 1819
  - topic_metadata:
      name: /flight_events
      type: rocket_sim_msgs/msg/FlightEvent
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 2
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - ndrt_2020_raven_0.mcap
  files:
  - path: ndrt_2020_raven_0.mcap
    starting_time:
      nanoseconds_since_epoch: 0
    duration:
      nanoseconds: 90945000000
    message_count: 3640
  custom_data: {}
  ros_distro: jazzy
