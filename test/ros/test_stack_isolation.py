"""A run is a closed world (#17 part 2): it walks in a ROS domain of its own, its bag directory is
claimed atomically, a replay does not reach it, and no message from outside the run steers it.

These are the process tests of it (launchers, domains, another process's node); what each node
does with a stranger's messages is tested in process (test_inproc_stack.py)."""

from __future__ import annotations

import os
import re
import subprocess

import pytest
from conftest import PYTHON, ROOT
from stack_helpers import (
    STACK,
    assert_walked_its_own_run,
    poll_until,
    read_topics,
    rejected_by,
    write_scenario,
)

WALK = (
    "name: {name}\nsteps: {steps}\nlambda: 0.5\nslope: {slope}\nreference: fixed\ncontrol: dclf\n"
)


def _env_as_a_user(**extra: str) -> dict:
    """The environment of a shell that sourced scripts/env.sh without naming a domain."""
    env = {k: v for k, v in os.environ.items() if k not in ("ROS_DOMAIN_ID",)}
    env.pop("WALKER_ROS_DEFAULT_DOMAIN", None)
    env.update(extra)
    return env


def _launch(bag, scenario, env, *extra: str) -> subprocess.Popen:
    return subprocess.Popen(
        [str(STACK), "--scenario", str(scenario), "--bag", str(bag), *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        cwd=ROOT,
        env=env,
    )


def _finish(proc: subprocess.Popen, timeout: float = 900) -> str:
    try:
        out, _ = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.terminate()
            proc.wait(30)
    return out


def _domain_printed(out: str) -> int:
    m = re.search(r"ROS domain (\d+)", out)
    assert m, out
    return int(m.group(1))


PAPER = ROOT / "config" / "scenarios" / "paper_1_push.yaml"
PAPER_STEPS = 20
BIG = 2**31  # a uint32 step no int32 field can carry


def _forge(topic_cls: str, **fields):
    import importlib

    cls = getattr(importlib.import_module("walker_msgs.msg"), topic_cls)
    m = cls()
    for k, v in fields.items():
        setattr(m, k, v)
    return m


def test_two_launcher_runs_at_once_walk_in_domains_of_their_own_and_each_bag_holds_one_run(
    tmp_path,
):
    """Before: both walked in the default domain and each bag held both runs."""
    runs = []
    for i, (steps, slope) in enumerate(((8, 0.009), (11, 0.012))):
        (tmp_path / f"r{i}").mkdir()
        scn = write_scenario(
            tmp_path / f"walk{i}.yaml", WALK.format(name=f"w{i}", steps=steps, slope=slope)
        )
        runs.append((tmp_path / f"r{i}" / "bag", scn, steps))
    procs = [_launch(bag, scn, _env_as_a_user()) for bag, scn, _ in runs]
    outs = [_finish(p) for p in procs]
    for p, out in zip(procs, outs, strict=True):
        assert p.returncode == 0, out
    domains = [_domain_printed(out) for out in outs]
    assert domains[0] != domains[1]
    assert os.environ["ROS_DOMAIN_ID"] not in map(str, domains)  # not this session's either
    for (bag, scn, steps), d in zip(runs, domains, strict=True):
        assert (bag.parent / "bag.logs" / "ros_domain_id").read_text().strip() == str(d)
        assert_walked_its_own_run(bag, scn, steps, tmp_path)


def test_two_launchers_given_one_bag_the_second_stops_and_nothing_is_overwritten(tmp_path):
    """Before: the first walked the second's scenario and its logs were overwritten."""
    bag = tmp_path / "bag"
    scn_a = write_scenario(tmp_path / "a.yaml", WALK.format(name="a", steps=8, slope=0.009))
    scn_b = write_scenario(tmp_path / "b.yaml", WALK.format(name="b", steps=5, slope=0.012))
    first = _launch(bag, scn_a, _env_as_a_user())
    # the second starts once the first has claimed the bag: a fixed 0.3 s head start was not
    # enough under load (the second's mkdir came first, and the first was refused)
    claimed = (tmp_path / "bag.logs").is_dir
    poll_until(claimed, 60, "the first launcher to claim the bag", [first], period_s=0.01)
    second = _launch(bag, scn_b, _env_as_a_user())
    out_b = _finish(second)
    out_a = _finish(first)
    assert first.returncode == 0, out_a
    assert second.returncode == 2, out_b
    assert "already exists" in out_b
    assert_walked_its_own_run(bag, scn_a, 8, tmp_path)
    overlay = (tmp_path / "bag.logs" / "scenario_params.yaml").read_text()
    assert str(scn_a.resolve()) in overlay and str(scn_b.resolve()) not in overlay
    sim_log = (tmp_path / "bag.logs" / "sim.log").read_text()
    assert "'a'" in sim_log and "'b'" not in sim_log


def test_an_existing_empty_bag_directory_is_refused_and_left_as_it_was(tmp_path):
    bag = tmp_path / "bag"
    bag.mkdir()
    scn = write_scenario(tmp_path / "a.yaml", WALK.format(name="a", steps=3, slope=0.009))
    out = _finish(_launch(bag, scn, _env_as_a_user()), 60)
    assert "already exists" in out
    assert list(bag.iterdir()) == [] and not (tmp_path / "bag.logs").exists()


def test_walker_push_joins_a_run_by_its_bag_and_does_not_reach_it_from_elsewhere(tmp_path):
    """--run BAG finds the run's domain; a push in another domain finds no simulator."""
    scn = write_scenario(tmp_path / "walk.yaml", WALK.format(name="w", steps=34, slope=0.009))
    rate = tmp_path / "rate.yaml"  # 1 kHz: slow enough for walker_push to start and match
    rate.write_text("/**:\n  ros__parameters:\n    control_rate_hz: 1000.0\n")
    bag = tmp_path / "bag"
    proc = _launch(bag, scn, _env_as_a_user(WALKER_STACK_EXTRA_PARAMS=str(rate)))
    try:
        domain_file = tmp_path / "bag.logs" / "ros_domain_id"
        poll_until(domain_file.exists, 300, "the launcher's domain file", [proc], None, 0.1)

        def push(*args: str) -> subprocess.CompletedProcess:
            return subprocess.run(
                [PYTHON, "-m", "walker_ros.cli.push", "--impulse", "0.025", *args],
                capture_output=True,
                text=True,
                cwd=ROOT,
                timeout=300,
            )

        outside = push("--at-step", "20", "--timeout", "4")  # this session's domain
        assert outside.returncode == 1 and "no simulator" in outside.stderr, outside.stderr
        inside = push("--at-step", "24", "--run", str(bag))
        assert inside.returncode == 0, inside.stderr
        out = _finish(proc)
    finally:
        if proc.poll() is None:
            proc.terminate()
            proc.wait(30)
    assert proc.returncode == 0, out
    mids = {m.step: m for m in read_topics(bag)["/walker/mid_stance"]}
    assert mids[24].impulse_applied == pytest.approx(0.025)
    assert all(m.impulse_applied == 0.0 for k, m in mids.items() if k != 24)


def test_walker_push_run_of_a_directory_that_is_no_run_says_so(tmp_path):
    res = subprocess.run(
        [PYTHON, "-m", "walker_ros.cli.push", "--impulse", "0.02", "--run", str(tmp_path / "x")],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=60,
    )
    assert res.returncode == 2 and "is not a launcher run" in res.stderr, res.stderr


def test_walker_replay_of_another_bag_does_not_reach_a_running_stack(tmp_path):
    """Before: a replay in the default domain while a stack ran gave 20 fallbacks and every step
    differed from walker_sim. The stack runs in this session's domain (named: the environment's
    ROS_DOMAIN_ID), the replay is started the way the README shows it, in the same shell."""
    from inproc_stack import record_bag

    (tmp_path / "old").mkdir()
    old_scn = write_scenario(tmp_path / "old.yaml", WALK.format(name="o", steps=20, slope=0.012))
    record_bag(tmp_path / "old", old_scn)  # the bag to replay: a run recorded in this process
    (tmp_path / "new").mkdir()
    scn = write_scenario(tmp_path / "new.yaml", WALK.format(name="n", steps=20, slope=0.009))
    rate = tmp_path / "rate.yaml"
    rate.write_text("/**:\n  ros__parameters:\n    control_rate_hz: 1000.0\n")
    env = dict(os.environ, WALKER_STACK_EXTRA_PARAMS=str(rate))
    proc = _launch(tmp_path / "new" / "bag", scn, env)
    replay = subprocess.Popen(
        [PYTHON, "-m", "walker_ros.cli.replay", str(tmp_path / "old" / "bag"), "--loop",
         "--rate", "4", "--quiet"],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )  # fmt: skip
    try:
        out = _finish(proc)
    finally:
        replay.terminate()
        replay_out, _ = replay.communicate(timeout=30)
    assert proc.returncode == 0, out
    assert f"ROS domain {os.environ['ROS_DOMAIN_ID']} " in out  # the one named
    assert _domain_printed(replay_out) != int(os.environ["ROS_DOMAIN_ID"]), replay_out
    assert_walked_its_own_run(tmp_path / "new" / "bag", scn, 20, tmp_path)


def test_a_stranger_in_another_process_is_refused_while_it_publishes_and_the_run_recovers(
    tmp_path, ros_graph
):
    """A forged FootStrike (step 2^31) from the test's own node, a participant of another
    process: its node name is discovered after its writer (held, then refused), the estimator
    refuses foot strikes while it is there and says so, and once it has gone the run is under
    control again and walks to its end."""
    from walker_msgs.msg import FootStrike, MidStance

    from walker_ros.ros import qos

    node = ros_graph.node
    seen: list[int] = []
    node.create_subscription(
        MidStance, f"/walker/{qos.MID_STANCE}", lambda m: seen.append(m.step), qos.EVENTS
    )
    rate = tmp_path / "rate.yaml"  # 1 kHz: still walking when the stranger has come and gone
    rate.write_text("/**:\n  ros__parameters:\n    control_rate_hz: 1000.0\n")
    env = dict(os.environ, WALKER_STACK_EXTRA_PARAMS=str(rate))
    proc = _launch(tmp_path / "bag", PAPER, env, "--steps", str(PAPER_STEPS))
    try:
        ros_graph.spin_until(lambda: seen and max(seen) >= 2, 600, "the stack walking")
        pub = node.create_publisher(FootStrike, f"/walker/{qos.FOOT_STRIKE}", qos.EVENTS)
        ros_graph.spin_until(lambda: pub.get_subscription_count() >= 3, 60, "matching")
        pub.publish(FootStrike(step=BIG - 1, phi_before=-0.2, stance_angle_to_gravity=0.1))
        at = max(seen)
        log_path = tmp_path / "bag.logs" / "slope_estimator.log"
        named = "walker_test_probe publishes on /walker/foot_strike"
        # the stranger stays until the estimator's graph has named it (a new participant's node
        # names took over 2 s to be discovered under the full suite; gone before that, its
        # message was refused as 'held ..., which then left' and the stranger never named)
        ros_graph.spin_until(
            lambda: max(seen) >= at + 2 and named in log_path.read_text(errors="replace"),
            120,
            "two more steps and the estimator naming the stranger",
        )
        node.destroy_publisher(pub)
        ros_graph.spin_until(lambda: proc.poll() is not None, 900, "the run to end")
        out = _finish(proc)
    finally:
        if proc.poll() is None:
            proc.terminate()
            proc.wait(30)
    assert proc.returncode == 0, out
    msgs = read_topics(tmp_path / "bag")
    assert [m.step for m in msgs["/walker/mid_stance"]] == list(range(PAPER_STEPS + 1))
    assert all(e.step != BIG - 1 for e in msgs["/walker/slope_estimate"])
    assert rejected_by(msgs, "slope_estimator").get(qos.FOOT_STRIKE, 0) >= 1
    log = log_path.read_text()
    assert named in log, log[-2000:]
    sim = [
        {kv.key: kv.value for kv in st.values}
        for d in msgs["/diagnostics"]
        for st in d.status
        if st.name == "/walker/sim"
    ]
    assert sim[-1]["fallback active for"] == "none", sim[-1]
