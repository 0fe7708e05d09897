seed: 7
run:
  log_level: debug
