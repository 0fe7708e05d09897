# Fixture: a 40 x 30 x 12 cell map with a ground layer, three walls with gaps and a tower.
# Boxes are inclusive cell index ranges (docs/map-formats.md).
size: [40, 30, 12]
cell_size: 1.0
boxes:
  - {min: [0, 0, 0], max: [39, 29, 0]}     # ground
  - {min: [10, 0, 0], max: [11, 21, 8]}    # wall with a gap at y = 22..29
  - {min: [20, 8, 0], max: [21, 29, 8]}    # wall with a gap at y = 0..7
  - {min: [30, 0, 0], max: [31, 21, 5]}    # low wall: gap at the far end, or over the top
  - {min: [24, 12, 0], max: [27, 15, 10]}  # tower
