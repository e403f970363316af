"""The robustness study's plumbing (walker_ros/analysis/robustness.py) that no sweep test covers."""

from __future__ import annotations

from walker_ros.analysis.robustness import _progress


def test_progress_is_said_at_every_tenth_of_the_chunks_and_at_the_end():
    said: list[str] = []
    report = _progress(said.append, "survival map")
    for done in range(1, 136):
        report(done, 135)
    assert len(said) == 11  # 13, 26, ..., 130 and 135
    assert said[0] == "robustness: survival map, 13 of 135 chunks done"
    assert said[-1] == "robustness: survival map, 135 of 135 chunks done"
    few: list[str] = []
    for done in range(1, 5):
        _progress(few.append, "random terrain")(done, 4)
    assert few == [f"robustness: random terrain, {k} of 4 chunks done" for k in range(1, 5)]
