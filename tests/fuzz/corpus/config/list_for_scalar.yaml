env:
  speed: [1, 2]
