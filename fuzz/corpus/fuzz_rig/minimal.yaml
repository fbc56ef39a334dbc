lidars:
  - name: lidar
    T_body_sensor: {xyz: [0, 0, 0], rpy_deg: [0, 0, 0]}
