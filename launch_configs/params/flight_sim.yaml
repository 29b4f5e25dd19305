/**:
  ros__parameters:
    publish_rate: 100.0
    weather_timeout: 5.0
    wait_for_subscribers: 1     # the recorder: miss nothing
    frame_id: map
    child_frame_id: base_link
    imu_frame_id: base_link
    accel_noise: 0.0
    gyro_noise: 0.0
