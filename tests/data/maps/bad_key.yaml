size: [10, 10, 5]
boxs:
  - {min: [0, 0, 0], max: [3, 3, 3]}
