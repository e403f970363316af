"""The robustness statistics' own bookkeeping (``walker_ros.analysis.robustness``): the trips and
pushed valleys of the control-rate study, counted from the terrain's own description."""

from __future__ import annotations

import bisect

import pytest

from walker_ros.analysis import robustness as R
from walker_ros.core.sim.random_terrain import TerrainSpec, random_terrain


def _pushes_at_drops(seed: int, steps: int) -> list[float]:
    """The impulses of the terrain's disturbances at steps whose slope is less than the step
    before's (the stance foot at a valley), read from the scenario mapping alone."""
    data = random_terrain(seed, TerrainSpec(steps=steps))
    profile = data["slope_profile"]
    starts = [p["from_step"] for p in profile]

    def slope(k: int) -> float:
        return profile[bisect.bisect_right(starts, k) - 1]["slope"]

    return [d["impulse"] for d in data["disturbances"] if slope(d["step"]) < slope(d["step"] - 1)]


@pytest.mark.parametrize("seed", [1, 3])
def test_pushed_valleys_are_the_terrains_pushes_where_the_slope_drops(seed):
    steps = 150
    row, points = R.rate_chunk(R.RateChunk(seed, steps, 200.0))
    col = {c: i for i, c in enumerate(R.RATE_COLUMNS)}
    expected = _pushes_at_drops(seed, steps)
    assert expected  # the check is about something
    assert [p for p, _ in points] == expected
    assert row[col["pushed_valleys"]] == len(expected)
    assert row[col["steps_until_fall"]] == steps and not row[col["fell"]]
    # a trip at a pushed valley is one whose dip passed the allowance by more than the tolerance
    past = sum(1 for _, d in points if d > 1e-6)
    assert row[col["trips_at_pushed_valleys"]] == past <= row[col["trips"]]


def test_the_rate_summary_adds_the_terrains_of_each_rate():
    col = R.RATE_COLUMNS
    rows = []
    for rate, seed, trips, pushed, dip in [
        (200.0, 0, 2, 5, 3e-6),
        (200.0, 1, 1, 7, -1e-7),
        (1000.0, 0, 0, 5, -2e-7),
    ]:
        values = dict.fromkeys(col, 0)
        values.update(seed=seed, control_rate_hz=rate, steps=100, steps_until_fall=100,
                      fell=False, trips=trips, trips_at_pushed_valleys=trips,
                      pushed_valleys=pushed, max_avoidable_dip=dip, cost_of_transport=0.02,
                      seconds=1.0)  # fmt: skip
        rows.append(tuple(values[c] for c in col))
    slow, fast = R.rate_summary(rows)
    assert (slow["rate_hz"], slow["terrains"], slow["steps"]) == (200.0, 2, 200)
    assert (slow["trips"], slow["pushed_valleys"], slow["max_avoidable_dip"]) == (3, 12, 3e-6)
    assert (fast["trips"], fast["pushed_valleys"], fast["terrains"]) == (0, 5, 1)
    table = "\n".join(R.rate_lines(rows))
    assert "| 200 | 2 | 200 | 0 | 3 | 3 | 12 | 3.00e-06 |" in table
    assert "| 1000 | 1 | 100 | 0 | 0 | 0 | 5 | none (every dip within it) |" in table
