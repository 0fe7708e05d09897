"""wingman.plan, wingman.load_map, wingman.scenarios: the planner as `wingman plan` runs it."""
import numpy as np
import pytest

import wingman

BOXES = "tests/data/maps"


def free_cell(occupied, rng, z=None):
    nx, ny, nz = occupied.shape
    while True:
        p = (int(rng.integers(2, nx - 2)), int(rng.integers(2, ny - 2)), z if z is not None else int(rng.integers(1, nz - 2)))
        if not occupied[p]:
            return p


def test_load_map_gives_the_cli_map():
    m = wingman.load_map("city:seed=1")
    assert m["shape"] == m["occupied"].shape
    assert m["occupied"].dtype == np.uint8
    assert 0 < m["occupied"].mean() < 0.5
    assert m["occupied"][:, :, 0].sum() >= m["occupied"][:, :, -1].sum()  # buildings stand on the ground
    with pytest.raises(wingman.MapError):
        wingman.load_map("boxes:/no/such/file.yaml")


def test_plan_returns_a_smoothed_collision_free_path_from_start_to_goal():
    occupied = wingman.load_map("city:seed=1")["occupied"]
    rng = np.random.default_rng(4)
    start, goal = free_cell(occupied, rng, z=8), free_cell(occupied, rng, z=8)
    r = wingman.plan("city:seed=1", start, goal, full=True)
    path = r["path"]
    assert path.ndim == 2 and path.shape[1] == 3 and len(path) > 2
    assert np.linalg.norm(path[0] - start) < 1e-6 and np.linalg.norm(path[-1] - goal) < 1e-6
    assert r["collision_free"]
    # Never shorter than the straight line; never an absurd detour on an open city.
    straight = np.linalg.norm(np.subtract(goal, start))
    length = np.linalg.norm(np.diff(path, axis=0), axis=1).sum()
    assert straight - 1e-6 <= length <= 3 * straight + 10
    assert length == pytest.approx(r["length"])
    np.testing.assert_array_equal(wingman.plan("city:seed=1", start, goal), path)  # deterministic


def test_plan_reports_why_there_is_no_path():
    occupied = wingman.load_map("city:seed=1")["occupied"]
    inside = tuple(int(v) for v in np.argwhere(occupied[:, :, 1])[0][:2]) + (1,)
    with pytest.raises(wingman.PlanningError) as e:
        wingman.plan("city:seed=1", inside, (5, 5, 8))
    assert e.value.status != "success" and e.value.message
    with pytest.raises(ValueError, match="3 coordinates"):
        wingman.plan("city:seed=1", (1, 2), (5, 5, 8))


def test_scenarios_hold_the_paths_the_environment_flies(small_config):
    train = wingman.scenarios("train", config=small_config)
    assert len(train) == 9
    s = train[0]
    assert s["path"].shape[1] == 3 and s["masters"] and s["masters"][0]["path"].shape[1] == 3
    assert np.linalg.norm(s["path"][0] - s["start"]) < 1e-6
    held_out = wingman.scenarios("held-out", config=small_config)
    assert len(held_out) == 6
    assert {tuple(h["start"]) for h in held_out}.isdisjoint({tuple(t["start"]) for t in train})
