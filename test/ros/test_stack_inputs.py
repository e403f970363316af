"""Every input of a run is in its bag and in the analysis: pushes at a step and on arrival,
accepted and refused (walker_push exits non-zero when refused), a lambda changed while running
(each step judged with the lambda in force); one time base (sim time) for every stamp, which a
third-party rclpy node on sim time sees within a tick of its clock; a `/**` parameters file
with a parameter some nodes lack starts the stack, a typo under a node's own name still stops it."""

from __future__ import annotations

import csv
import itertools
import subprocess

import pytest
from conftest import PYTHON, ROOT
from stack_helpers import read_topics, run_stack, start_stack, write_scenario

WALK = "name: walk\nsteps: {steps}\nlambda: 0.5\nslope: 0.009\nreference: fixed\ncontrol: dclf\n"


def _tool(module: str, *args: str, timeout: float = 90) -> subprocess.CompletedProcess:
    return subprocess.run(
        [PYTHON, "-m", f"walker_ros.cli.{module}", *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=timeout,
    )


def _analyze(bag, out) -> None:
    res = subprocess.run(
        [PYTHON, "-m", "walker_ros.cli.analyze", str(bag), "--out", str(out), "--no-gif"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert res.returncode == 0, res.stdout + res.stderr


def test_every_push_and_a_lambda_change_are_in_the_bag_and_the_analysis(tmp_path, ros_graph):
    from walker_msgs.msg import MidStance

    from walker_ros.ros import qos

    steps = 75
    scn = write_scenario(tmp_path / "walk.yaml", WALK.format(steps=steps))
    seen: list[int] = []
    ros_graph.node.create_subscription(
        MidStance, "/walker/mid_stance", lambda m: seen.append(m.step), qos.EVENTS
    )
    rate = tmp_path / "rate.yaml"  # 1 kHz: a slow walk, so the tools hit steps still to come
    rate.write_text("/**:\n  ros__parameters:\n    control_rate_hz: 1000.0\n")
    bag = tmp_path / "bag"
    proc = start_stack(bag, scn, extra_params=rate)
    try:
        ros_graph.spin_until(lambda: seen and max(seen) >= 1, 120, "the stack walking")
        at = max(seen) + 12
        # each lambda gets a push of its own to reject, so no verdict depends on how long the
        # tools take: this one is rejected at lambda 0.5 (about 8 steps, |error| >
        # disturbance_threshold) before or while lambda is lowered (that tool once took 8 steps
        # under load, after the rejection had ended); the one sent on arrival below comes once
        # the new lambda is in force and is rejected at 0.2
        a = _tool("push", "--impulse", "0.06", "--at-step", str(at))
        assert a.returncode == 0 and "scheduled" in a.stdout, a.stdout + a.stderr
        b = _tool("push", "--impulse", "5")  # beyond max_impulse (0.5)
        assert b.returncode == 3 and "REFUSED" in b.stderr and "max_impulse" in b.stderr, b
        c = _tool("push", "--impulse", "0.01", "--at-step", "0")
        assert c.returncode == 3 and "already passed" in c.stderr, c
        ros_graph.spin_until(lambda: max(seen) >= at + 4, 240, "rejecting the push")
        # the tool's own discovery of the node gets a minute: under load (the suite on every
        # core beside this 1 kHz stack) it once missed the default 10 s
        lam = _tool("param", "set", "/walker/dclf_controller", "lambda", "0.2", "--timeout", "60")
        assert lam.returncode == 0, lam.stdout + lam.stderr
        # the new lambda is in force from the next command on; the tool's own start takes a
        # few steps of this walk (one took six), so the steps to walk at it are counted from
        # the step seen when it returned, not from the push
        for _ in range(200):  # take the mid-stances that came while the tool ran
            ros_graph.executor.spin_once(timeout_sec=0.0)
        set_at = max(seen)
        ros_graph.spin_until(
            lambda: max(seen) >= max(at + 12, set_at + 6), 240, "walking at the new lambda"
        )
        d = _tool("push", "--impulse", "0.03")  # on arrival, mid-step
        assert d.returncode == 0 and "applied" in d.stdout, d.stdout + d.stderr
        out, _ = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.terminate()
            proc.wait(30)
    assert proc.returncode == 0, out

    msgs = read_topics(bag)
    # the sim's own record of the push at a step: on that step's mid-stance message, no other
    mids = {m.step: m for m in msgs["/walker/mid_stance"]}
    assert mids[at].impulse_applied == pytest.approx(0.06)
    assert all(m.impulse_applied == 0.0 for k, m in mids.items() if k < at)
    sent = msgs["/walker/disturbance"]
    assert sorted(m.impulse for m in sent) == [0.01, 0.03, 0.06, 5.0]  # every request
    outcomes = {}
    for o in msgs["/walker/disturbance_outcome"]:
        outcomes.setdefault(round(o.impulse, 6), []).append(o)
    assert [o.status for o in outcomes[0.06]] == ["scheduled", "applied"]
    assert outcomes[0.06][1].step == at
    assert [o.status for o in outcomes[5.0]] == ["refused"]
    assert [o.status for o in outcomes[0.01]] == ["refused"]
    (now,) = outcomes[0.03]
    assert now.status == "applied" and not now.at_step
    # the tools' own stamps (requests, their nodes' parameter events) are sim time too
    clocks = msgs["/clock"]
    last = clocks[-1].clock.sec * 10**9 + clocks[-1].clock.nanosec
    for m in [*sent, *msgs["/parameter_events"]]:
        st = m.header.stamp if hasattr(m, "header") else m.stamp
        assert 0 <= st.sec * 10**9 + st.nanosec <= last, m
    assert any(e.node == "/walker/dclf_controller" for e in msgs["/parameter_events"])
    ids = {m.request_id for m in sent}
    assert len(ids) == 4 and {o.request_id for o in msgs["/walker/disturbance_outcome"]} == ids

    _analyze(bag, tmp_path / "analysis")
    rows = list(csv.DictReader((tmp_path / "analysis" / "steps.csv").open()))
    by_step = {int(r["step"]): r for r in rows}
    assert float(by_step[at]["impulse"]) == pytest.approx(0.06)
    assert float(by_step[at]["impulse_time"]) == float(by_step[at]["time"])  # at the mid-stance
    k_now = now.step
    assert float(by_step[k_now]["impulse"]) == pytest.approx(0.03)
    t_now = float(by_step[k_now]["impulse_time"])
    assert float(by_step[k_now]["time"]) < t_now < float(by_step[k_now + 1]["time"])
    assert t_now == pytest.approx(now.time_dimensionless, abs=0)
    pushed = {k for k, r in by_step.items() if float(r["impulse"]) != 0.0}
    assert pushed == {at, k_now}
    table = list(csv.DictReader((tmp_path / "analysis" / "disturbances.csv").open()))
    assert sorted(r["status"] for r in table) == [
        "applied", "applied", "refused", "refused", "scheduled"
    ]  # fmt: skip

    # each step judged with the lambda in force: the analysis's per-step lambda ...
    lams = {k: float(r["dclf_lambda"]) for k, r in by_step.items() if r["dclf_lambda"] != "nan"}
    changed = min(k for k, v in lams.items() if v == 0.2)
    assert at + 4 <= changed < k_now
    assert all(v == (0.5 if k < changed else 0.2) for k, v in lams.items())
    # ... against the walk itself: V_k recomputed from the mid-stance velocities and the
    # reference shrinks by 1 - lambda_k on every step from the push at step `at` on (but the
    # step the push on arrival lands in), and each lambda has steps of rejecting a push
    v = {
        k: (float(r["theta_dot_mid"]) - float(r["theta_dot_ref"])) ** 2 for k, r in by_step.items()
    }
    checked = {0.5: 0, 0.2: 0}
    rejecting = {0.5: 0, 0.2: 0}
    for k in range(at, max(v)):
        if k != k_now and v[k] > 1e-12 and k + 1 in v:
            assert v[k + 1] / v[k] == pytest.approx(1 - lams[k], abs=1e-6), k
            checked[lams[k]] += 1
            both = (by_step[k]["mode"], by_step[k + 1]["mode"])
            rejecting[lams[k]] += both == ("rejecting_disturbance",) * 2
    assert checked[0.5] >= 3 and checked[0.2] >= 3, checked
    assert rejecting[0.5] >= 3 and rejecting[0.2] >= 3, rejecting
    report = (tmp_path / "analysis" / "report.md").read_text()
    assert f"lambda from step {changed}" in report
    assert "expected 1 - lambda = 0.800000" in report and "REFUSED" not in report
    assert "max_impulse" in report  # the refused request and its reason


def test_one_time_base_a_third_party_node_on_sim_time_sees_stamps_on_its_clock(tmp_path, ros_graph):
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.parameter import Parameter
    from sensor_msgs.msg import JointState

    # a node as anyone would write it: rclpy defaults, default QoS, use_sim_time set
    node = rclpy.create_node(
        "third_party",
        context=ros_graph.context,
        parameter_overrides=[Parameter("use_sim_time", value=True)],
    )
    ros_graph.executor.add_node(node)
    lags: list[int] = []
    diag_lags: list[int] = []

    def on_js(msg) -> None:
        now = node.get_clock().now().nanoseconds
        if now > 0:
            lags.append(now - (msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec))

    def on_diag(msg) -> None:
        now = node.get_clock().now().nanoseconds
        if now > 0 and msg.header.stamp.sec + msg.header.stamp.nanosec > 0:
            diag_lags.append(now - (msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec))

    node.create_subscription(JointState, "/walker/joint_states", on_js, 10)
    node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 10)
    # realtime, as a robot runs: in lockstep the stack runs several times faster than real
    # time and an outside node reading two topics can fall a few ticks behind. Passive: late
    # ticks on a loaded machine (held torques) cannot make it fall.
    scn = write_scenario(
        tmp_path / "walk.yaml", "name: p\nsteps: 8\nslope: 0.009\ncontrol: passive\n"
    )
    mode = tmp_path / "realtime.yaml"
    mode.write_text(  # at half real time: the machine is shared, the node needs some slack
        "/**/sim:\n  ros__parameters:\n    mode: realtime\n    real_time_factor: 0.5\n"
    )
    proc = start_stack(tmp_path / "bag", scn, extra_params=mode)
    try:
        ros_graph.spin_until(lambda: proc.poll() is not None, 240, "the run")
    finally:
        if proc.poll() is None:
            proc.terminate()
            proc.wait(30)
        ros_graph.executor.remove_node(node)
        node.destroy_node()
    assert proc.returncode == 0, proc.stdout.read()
    tick_ns = 5_000_000
    assert len(lags) > 500
    lags.sort()
    q = {f: lags[int(f * (len(lags) - 1))] for f in (0.0, 0.025, 0.5, 0.975, 1.0)}
    spread = {f: v / 1e6 for f, v in q.items()}  # ms
    # /clock goes out before the data stamped with it, and rclpy's /clock reader keeps only the
    # latest: a node that is slow to take its joint states (load) sees them late on its clock,
    # never early. So what holds under any load: stamps ahead of the node's clock by a tick at
    # most, but for a few (the executor takes its two subscriptions in an order of its own: one
    # tick early was as common as 0 on an idle machine), some message taken within a tick (the
    # node caught up at least once: one time base), and none later than the run's sim time.
    # How far the bulk trails is load, printed and not judged (on an idle machine the
    # 2.5-97.5 % range was within a tick; stop 35's CI showed another node 2.5 s behind).
    assert -tick_ns <= q[0.025] and -20 * tick_ns <= q[0.0], spread
    assert min(abs(lag) for lag in lags) <= tick_ns, spread
    print(f"third-party lag (ms) by quantile: {spread}")
    assert diag_lags

    # every stamp in the bag is sim time: none beyond the last /clock (plus a tick)
    msgs = read_topics(tmp_path / "bag")
    clocks = msgs.pop("/clock")
    last = clocks[-1].clock.sec * 10**9 + clocks[-1].clock.nanosec
    stamped = 0
    for topic, lst in msgs.items():
        for m in lst:
            st = getattr(getattr(m, "header", None), "stamp", None) or getattr(m, "stamp", None)
            if st is None:
                continue
            stamped += 1
            assert 0 <= st.sec * 10**9 + st.nanosec <= last + tick_ns, (topic, st)
    assert stamped > 1000
    # the third party's lags too lie within the run (on wall time they were 1.8e9 s off)
    assert q[1.0] <= last, spread
    assert all(abs(lag) <= last for lag in diag_lags), diag_lags[:5]
    assert "/rosout" not in msgs  # rcl stamps its log messages in wall time: not recorded


def test_a_wildcard_parameter_some_nodes_lack_starts_the_stack(tmp_path):
    import os

    from mcap.reader import make_reader

    extra = tmp_path / "all.yaml"
    extra.write_text("/**:\n  ros__parameters:\n    marker_rate_hz: 5.0\n    foot_mass_kg: 0.02\n")
    scn = write_scenario(tmp_path / "walk.yaml", WALK.format(steps=4))
    res = run_stack(
        tmp_path / "bag", scn, env=dict(os.environ, WALKER_STACK_EXTRA_PARAMS=str(extra))
    )
    assert res.returncode == 0, res.stdout + res.stderr
    with next((tmp_path / "bag").glob("*.mcap")).open("rb") as f:
        meta = {m.name: m.metadata for m in make_reader(f).iter_metadata()}
    sim = meta["parameters:/walker/sim"]
    assert float(sim["foot_mass_kg"]) == 0.02  # the sim has it: taken from the /** section
    # ... but a section naming the node is more specific (config/sim_node.yaml), as in rcl
    assert float(sim["marker_rate_hz"]) == 30.0
    for node in ("slope_estimator", "gait_supervisor", "dclf_controller", "swing_controller"):
        assert "marker_rate_hz" not in meta[f"parameters:/walker/{node}"]  # ignored there
    # the swing controller has the same foot mass: its HipTorque.effort is in N m, tau x m g l
    assert float(meta["parameters:/walker/swing_controller"]["foot_mass_kg"]) == 0.02
    # ... and the joint state carries the applied torque: the same N m (to the round trip)
    msgs = read_topics(tmp_path / "bag")
    answers: dict[int, list[float]] = {}
    for m in msgs["/walker/hip_torque"]:
        answers.setdefault(m.tick, []).append(m.effort)
    torques = {t: e[0] for t, e in answers.items() if len(e) == 1}  # answered once: applied
    js = msgs["/walker/joint_states"]
    checked = 0
    for prev, cur in itertools.pairwise(js):
        tick = round((prev.header.stamp.sec + prev.header.stamp.nanosec * 1e-9) * 200)
        if tick in torques and torques[tick] != 0.0:
            assert cur.effort[1] == pytest.approx(torques[tick], rel=1e-12)
            checked += 1
    assert checked > 100


def test_a_typo_under_a_nodes_own_name_stops_the_stack_quietly_naming_it(tmp_path):
    import os

    extra = tmp_path / "typo.yaml"
    extra.write_text("/**/slope_estimator:\n  ros__parameters:\n    gate_sigmaa: 3.0\n")
    scn = write_scenario(tmp_path / "walk.yaml", WALK.format(steps=4))
    res = run_stack(
        tmp_path / "bag", scn, env=dict(os.environ, WALKER_STACK_EXTRA_PARAMS=str(extra))
    )
    assert res.returncode == 1, res.stdout + res.stderr
    assert "slope_estimator exited early" in res.stderr and "'gate_sigmaa'" in res.stderr
    logs = "".join(p.read_text() for p in (tmp_path / "bag.logs").glob("*.log"))
    assert "Traceback" not in res.stdout + res.stderr + logs
