# An example site file for `wearmap simulate --site data/sites/office.yaml`:
# a 7.6 m x 5.4 m x 2.9 m office with a meeting table, a cabinet and a turned chair.
# Boxes are solid, axis-aligned {min, max} in metres (optional yaw_deg turns a box about its
# centre, reflectivity 0..1 drives the intensity). The route is a closed loop of [x, y] waypoints
# (the walk starts at the first one); references without a value get the exact one from the boxes.
name: office
floor_z: 0.0
boxes:
  - {min: [-0.3, -0.3, -0.3], max: [7.9, 5.7, 0.0], reflectivity: 0.3}   # floor
  - {min: [-0.3, -0.3, 2.9], max: [7.9, 5.7, 3.2], reflectivity: 0.7}    # ceiling
  - {min: [-0.3, -0.3, 0.0], max: [0.0, 5.7, 2.9], reflectivity: 0.6}    # west wall
  - {min: [7.6, -0.3, 0.0], max: [7.9, 5.7, 2.9], reflectivity: 0.6}     # east wall
  - {min: [0.0, -0.3, 0.0], max: [7.6, 0.0, 2.9], reflectivity: 0.6}     # south wall
  - {min: [0.0, 5.4, 0.0], max: [7.6, 5.7, 2.9], reflectivity: 0.6}      # north wall
  - {min: [2.5, 2.0, 0.72], max: [5.0, 3.4, 0.76], reflectivity: 0.45}   # table top
  - {min: [3.5, 2.5, 0.0], max: [4.0, 2.9, 0.72], reflectivity: 0.45}    # table pedestal
  - {min: [7.0, 3.0, 0.0], max: [7.6, 4.0, 2.0], reflectivity: 0.4}      # cabinet
  - {min: [1.75, 2.45, 0.0], max: [2.25, 2.95, 0.9], yaw_deg: 30}        # chair
route:
  - [1.2, 1.2]
  - [6.4, 1.2]
  - [6.4, 4.3]
  - [1.2, 4.3]
references:
  - name: Office length
    between:
      - {min: [-0.15, 1.0, 0.3], max: [0.15, 2.8, 2.5]}
      - {min: [7.45, 1.0, 0.3], max: [7.75, 2.8, 2.5]}
  - name: Office width
    between:
      - {min: [2.0, -0.15, 0.3], max: [5.0, 0.15, 2.5]}
      - {min: [2.0, 5.25, 0.3], max: [5.0, 5.55, 2.5]}
  - name: Office height
    between:
      - {min: [5.2, 2.0, -0.15], max: [6.0, 3.5, 0.15]}
      - {min: [5.2, 2.0, 2.75], max: [6.0, 3.5, 3.05]}
