unknown_key: 3
