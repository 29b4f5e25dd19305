/**:
  ros__parameters:
    publish_rate: 100.0
    weather_timeout: 30.0       # discovery of the latched forecast can take seconds
    wait_for_subscribers: 1     # the recorder: miss nothing
    frame_id: map
    child_frame_id: base_link
    imu_frame_id: base_link
    accel_noise: 0.0
    gyro_noise: 0.0
