body_frame: backpack            # the frame whose trajectory is estimated
lidars:
  - name: horizontal
    dir: lidar
    model: VLP-16
    rate_hz: 10
    T_body_sensor: {xyz: [0.0, 0.0, 0.45], rpy_deg: [0.0, 0.0, 0.0]}
  - name: vertical
    dir: lidar2
    model: VLP-16
    rate_hz: 10
    T_body_sensor: {xyz: [0.0, -0.15, 0.2], rpy_deg: [0.0, 60.0, 0.0]}
imu:
  T_body_sensor: {xyz: [0.0, -0.1, 0.0], rpy_deg: [0.0, 0.0, 0.0]}
  roll_pitch_stddev_deg: 0.2
  heading_stddev_deg: 0.2
initial_pose:                   # optional control: pose of the body in the world at the first sweep
  xyz: [0, 0, 0]
  rpy_deg: [0, 0, 0]
