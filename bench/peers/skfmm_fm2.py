#!/usr/bin/python3
"""scikit-fmm and SciPy peers of the planner benchmark (bench/suites/planner).

Reads the city grids that `wingman_bench_planner --export DIR` wrote (occupancy, Wingman's velocity
map W and arrival time T) and, on each, times scikit-fmm's FM² (skfmm.distance for the first wave,
W = min(d, s) / s, skfmm.travel_time from the goal for the second) and its second wave alone; then
runs skfmm.travel_time over Wingman's own W (first order, as Wingman's default) and reports the
largest difference to Wingman's T over the cells both reach. With SciPy installed, also times
scipy.ndimage.distance_transform_edt over the free cells (the exact EDT, as Wingman's first wave)
and reports the largest difference of the speed map W built from it to Wingman's.

  skfmm_fm2.py DIR [--repeat N]      prints one JSON object: {"grids": [...]}
"""
import json
import sys
import time

import numpy as np
import skfmm

try:
    from scipy import ndimage
except ImportError:  # the EDT row is then left empty
    ndimage = None


def best_of(fn, repeat):
    best = float("inf")
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best * 1e3, out


def goal_phi(shape, goal, radius=0.5):
    """Signed distance to a sphere of `radius` cells around the goal cell centre (zero contour)."""
    zz, yy, xx = np.indices(shape, dtype=np.float64)
    gz, gy, gx = goal
    return np.sqrt((zz - gz) ** 2 + (yy - gy) ** 2 + (xx - gx) ** 2) - radius


def main():
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    folder = sys.argv[1]
    repeat = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 3
    grids = json.load(open(f"{folder}/grids.json"))
    out = []
    for g in grids:
        name = g["name"]
        occ = np.load(f"{folder}/{name}_occupancy.npy").astype(bool)
        w_ours = np.load(f"{folder}/{name}_velocity.npy").astype(np.float64)
        t_ours = np.load(f"{folder}/{name}_arrival.npy").astype(np.float64)
        sat, vmin = g["saturation"], g["min_velocity"]
        phi_goal = goal_phi(occ.shape, g["goal"])
        reps = repeat if g["cells"] < 1_000_000 else 1

        def fm2():
            d = skfmm.distance(np.where(occ, -1.0, 1.0), dx=1.0, order=1)
            w = np.maximum(np.minimum(d, sat) / sat, vmin)
            w[occ] = 1.0
            return skfmm.travel_time(np.ma.MaskedArray(phi_goal, occ), w, dx=1.0, order=1)

        fm2_ms, _ = best_of(fm2, reps)
        speed = np.where(occ, 1.0, w_ours)
        masked = np.ma.MaskedArray(phi_goal, occ)
        fmm_ms, t_sk = best_of(lambda: skfmm.travel_time(masked, speed, dx=1.0, order=1), reps)
        # scikit-fmm's zero contour is `radius` = 0.5 cells from the goal centre, Wingman's is the
        # centre itself: compare after adding the 0.5 cell (at the goal's speed W = 1).
        t_sk = np.ma.filled(t_sk, np.nan) + 0.5
        both = (~occ) & (t_ours >= 0) & np.isfinite(t_sk)
        diff = np.abs(t_sk[both] - t_ours[both])
        zz, yy, xx = np.indices(occ.shape)
        gz, gy, gx = g["goal"]
        far = both & (((zz - gz) ** 2 + (yy - gy) ** 2 + (xx - gx) ** 2) > 4)
        diff_far = np.abs(t_sk[far] - t_ours[far])
        scipy_edt_ms = None
        edt_max_abs_diff = None
        if ndimage is not None:
            free = ~occ
            scipy_edt_ms, d_sp = best_of(lambda: ndimage.distance_transform_edt(free), reps)
            w_sp = np.maximum(np.minimum(d_sp, sat) / sat, vmin)
            edt_max_abs_diff = float(np.abs(w_sp[free] - w_ours[free]).max())
        out.append({
            "scipy_edt_ms": scipy_edt_ms,
            "scipy_w_max_abs_diff": edt_max_abs_diff,
            "cells": g["cells"],
            "skfmm_fm2_ms": fm2_ms,
            "skfmm_fmm_ms": fmm_ms,
            "max_abs_diff_vs_skfmm": float(diff.max()) if diff.size else None,
            "mean_abs_diff_vs_skfmm": float(diff.mean()) if diff.size else None,
            "max_abs_diff_beyond_2_cells": float(diff_far.max()) if diff_far.size else None,
            "max_arrival": float(t_ours[both].max()) if diff.size else None,
        })
    print(json.dumps({"grids": out}))


if __name__ == "__main__":
    main()
