#!/usr/bin/env python3
"""Writes the maps of evaluation tier T4: cities that no generator of Wingman made, each built by
another method than planner/maps.cpp's block grid, as box lists (docs/map-formats.md).

  campus.yaml      100 x 100 x 24: a few large buildings placed at random without a street grid
  oldtown.yaml      80 x  80 x 16: a built-up area cut by crooked narrow lanes (random walks)
  towerfield.yaml   90 x  90 x 36: thin towers of 1 to 3 cells on a jittered lattice

Deterministic (Python's random with fixed seeds): `python3 make_maps.py` rewrites the same files.
"""
import os
import random

HERE = os.path.dirname(os.path.abspath(__file__))


def write(name, size, heights, note):
    """heights: dict (x, y) -> building height in cells above the ground layer z = 0."""
    nx, ny, nz = size
    lines = [f"# {note}", f"# written by make_maps.py", f"size: [{nx}, {ny}, {nz}]", "boxes:",
             f"  - {{min: [0, 0, 0], max: [{nx - 1}, {ny - 1}, 0]}}"]
    # Runs along x of equal height become one box.
    for y in range(ny):
        x = 0
        while x < nx:
            h = heights.get((x, y), 0)
            if h <= 0:
                x += 1
                continue
            x1 = x
            while x1 + 1 < nx and heights.get((x1 + 1, y), 0) == h:
                x1 += 1
            lines.append(f"  - {{min: [{x}, {y}, 1], max: [{x1}, {y}, {min(h, nz - 1)}]}}")
            x = x1 + 1
    with open(os.path.join(HERE, name), "w") as f:
        f.write("\n".join(lines) + "\n")


def campus():
    rng = random.Random(11)
    nx, ny, nz = 100, 100, 24
    heights, placed = {}, []
    for _ in range(400):
        if len(placed) >= 9:
            break
        w, d = rng.randint(12, 26), rng.randint(10, 22)
        x0, y0 = rng.randint(3, nx - w - 3), rng.randint(3, ny - d - 3)
        if any(x0 < b[2] + 6 and b[0] < x0 + w + 6 and y0 < b[3] + 6 and b[1] < y0 + d + 6 for b in placed):
            continue
        placed.append((x0, y0, x0 + w, y0 + d))
        h = rng.randint(6, 18)
        for x in range(x0, x0 + w):
            for y in range(y0, y0 + d):
                heights[(x, y)] = h
        # A lower wing on one side.
        if rng.random() < 0.6:
            wx = x0 + w // 3
            for x in range(wx, min(nx - 2, wx + w // 3)):
                for y in range(y0 + d, min(ny - 2, y0 + d + 4)):
                    heights[(x, y)] = max(2, h // 3)
    write("campus.yaml", (nx, ny, nz), heights, "a campus: a few large buildings, no street grid")


def oldtown():
    rng = random.Random(23)
    nx, ny, nz = 80, 80, 16
    # Every 4 x 4 patch gets its own height; lanes and squares are cut out of it.
    patch = {(px, py): rng.randint(3, 11) for px in range(nx // 4 + 1) for py in range(ny // 4 + 1)}
    built = {(x, y): True for x in range(nx) for y in range(ny)}
    for _ in range(26):  # lanes: random walks two or three cells wide
        x, y = rng.randint(0, nx - 1), rng.randint(0, ny - 1)
        dx, dy = rng.choice([(1, 0), (-1, 0), (0, 1), (0, -1)])
        width = rng.randint(2, 3)
        for _ in range(rng.randint(40, 110)):
            for i in range(width):
                for j in range(width):
                    built[(min(nx - 1, max(0, x + i)), min(ny - 1, max(0, y + j)))] = False
            if rng.random() < 0.15:
                dx, dy = rng.choice([(dy, dx), (-dy, -dx), (dx, dy)])
            x, y = x + dx, y + dy
            if not (0 <= x < nx and 0 <= y < ny):
                break
    for _ in range(5):  # squares
        cx, cy, r = rng.randint(8, nx - 8), rng.randint(8, ny - 8), rng.randint(3, 6)
        for x in range(cx - r, cx + r):
            for y in range(cy - r, cy + r):
                built[(x, y)] = False
    heights = {(x, y): patch[(x // 4, y // 4)] for (x, y), b in built.items() if b}
    write("oldtown.yaml", (nx, ny, nz), heights, "an old town: crooked narrow lanes cut through dense blocks")


def towerfield():
    rng = random.Random(37)
    nx, ny, nz = 90, 90, 36
    heights = {}
    for gx in range(4, nx - 4, 7):
        for gy in range(4, ny - 4, 7):
            if rng.random() < 0.25:
                continue
            x0, y0 = gx + rng.randint(-2, 2), gy + rng.randint(-2, 2)
            w = rng.randint(1, 3)
            h = rng.randint(10, 34)
            for x in range(x0, x0 + w):
                for y in range(y0, y0 + w):
                    heights[(x, y)] = h
    write("towerfield.yaml", (nx, ny, nz), heights, "a field of thin towers on a jittered lattice")


if __name__ == "__main__":
    campus()
    oldtown()
    towerfield()
