"""The per-topic profile (``WALKER_ROS_PROFILE=1``): counts, total and longest call, and the
lines a node prints read back by ``make bench``."""

from __future__ import annotations

import time

from walker_ros.ros.profile import Profile, parse


def test_a_timed_callback_is_counted_with_its_total_and_its_longest_call():
    prof = Profile()
    pauses_s = [0.0, 0.02, 0.0]
    it = iter(pauses_s)
    fn = prof.timed("take", "/walker/joint_states", lambda: time.sleep(next(it)))
    for _ in pauses_s:
        fn()
    n, total_s, longest_s = prof.table[("take", "/walker/joint_states")]
    assert n == 3
    assert 0.02 <= longest_s <= total_s  # the longest is the one that slept
    rows = parse("\n".join(["noise", *prof.lines("/walker/sim")]))
    assert len(rows) == 1
    node, kind, topic, count, secs, longest = rows[0]
    assert (node, kind, topic, count) == ("/walker/sim", "take", "/walker/joint_states", 3)
    assert abs(secs - total_s) < 1e-6 and abs(longest - longest_s) < 1e-6
