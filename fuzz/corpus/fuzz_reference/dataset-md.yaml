distances:
  - name: Room 1 length
    value: 6.156                # metres, from the reference instrument
    between:                    # two planar surfaces, each given by an axis-aligned box in the world frame
      - {min: [0.0, 1.0, 0.5], max: [0.3, 5.0, 2.0]}
      - {min: [5.9, 1.0, 0.5], max: [6.4, 5.0, 2.0]}
  - name: Room 1 width
    value: 4.0
    between:
      - {min: [0.5, 0.0, 0.5], max: [5.5, 0.3, 2.0]}
      - {min: [0.5, 3.9, 0.5], max: [5.5, 4.2, 2.0]}
