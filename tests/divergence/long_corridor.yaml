# A 60 m x 2.2 m x 2.7 m corridor without doors, pillars or furniture: along its axis only the two
# end walls (20-40 m away from the walk) constrain a registration (divergence test (d), issue 7).
name: long-corridor
floor_z: 0.0
boxes:
  - {min: [-0.3, -0.3, -0.3], max: [60.3, 2.5, 0.0], reflectivity: 0.3}   # floor
  - {min: [-0.3, -0.3, 2.7], max: [60.3, 2.5, 3.0], reflectivity: 0.7}    # ceiling
  - {min: [-0.3, -0.3, 0.0], max: [60.3, 0.0, 2.7], reflectivity: 0.6}    # south wall
  - {min: [-0.3, 2.2, 0.0], max: [60.3, 2.5, 2.7], reflectivity: 0.6}     # north wall
  - {min: [-0.3, 0.0, 0.0], max: [0.0, 2.2, 2.7], reflectivity: 0.6}      # west end
  - {min: [60.0, 0.0, 0.0], max: [60.3, 2.2, 2.7], reflectivity: 0.6}     # east end
route:
  - [20.0, 1.1]
  - [45.0, 1.1]
  - [45.0, 1.4]
references:
  - name: Corridor length
    between:
      - {min: [-0.15, 0.3, 0.3], max: [0.15, 1.9, 2.4]}
      - {min: [59.85, 0.3, 0.3], max: [60.15, 1.9, 2.4]}
  - name: Corridor width
    between:
      - {min: [22.0, -0.15, 0.3], max: [32.0, 0.15, 2.4]}
      - {min: [22.0, 2.05, 0.3], max: [32.0, 2.35, 2.4]}
