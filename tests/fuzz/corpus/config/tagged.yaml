run: {dir: "x", name: !!binary "AAAA"}
