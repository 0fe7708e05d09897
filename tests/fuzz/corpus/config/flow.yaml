{seed: 1, run: [1, 2, 3]}
