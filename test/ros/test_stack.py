"""The node stack over topics, in lockstep, recorded to a bag that rosbags opens.

Runs the launcher (walker_stack: the five nodes and the recorder as separate processes) and
checks the bag against walker_sim and against a second run. A push sent with walker_push while
the stack walks, and the DCLF law's rate after it, are test_stack_inputs.py's."""

from __future__ import annotations

import contextlib
import os
import subprocess
import time

import pytest
from conftest import ROOT
from stack_helpers import (
    diagnostics_values,
    metadata_counts,
    read_topics,
    run_stack,
    run_walker_sim,
    start_stack,
    write_scenario,
)

SCENARIO = ROOT / "config" / "scenarios" / "paper_1_push.yaml"

STEPS = 6
#: a node started by hand is gone this long after the simulator ended its run (#22)
HAND_START_END_S = 10.0

TOPICS = {
    "/clock",
    "/diagnostics",
    "/walker/joint_states",
    "/walker/mid_stance",
    "/walker/foot_strike",
    "/walker/terrain",
    "/walker/markers",
    "/walker/slope_estimate",
    "/walker/gait_reference",
    "/walker/step_command",
    "/walker/hip_torque",
    "/walker/fall",
}


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    out = []
    for i in range(2):
        bag = tmp_path_factory.mktemp(f"stack{i}") / "bag"
        res = run_stack(bag, SCENARIO, STEPS)
        assert res.returncode == 0, res.stdout + res.stderr
        out.append((bag, res))
    return out


BAD_PARAMETERS = [
    ("sim_node", "mode:=warp", "mode"),
    ("sim_node", "scenario:=no_such_scenario", "scenario"),
    ("slope_estimator_node", "gate_sigma:=-1.0", "gate_sigma"),
    ("gait_supervisor_node", "reference_mode:=magic", "reference_mode"),
    ("dclf_controller_node", "lambda:=1.5", "lambda"),
    ("swing_controller_node", "correction_horizon:=-5.0", "correction_horizon"),
    ("recorder_node", "queue_depth:=0", "queue_depth"),
]


def test_bag_is_complete_and_rosbags_reads_it_with_its_own_schemas(two_runs):
    bag, _ = two_runs[0]
    msgs = read_topics(bag)
    assert TOPICS <= set(msgs), TOPICS - set(msgs)
    counts = metadata_counts(bag)
    for topic, lst in msgs.items():
        assert len(lst) == counts[topic], topic
    assert [m.step for m in msgs["/walker/mid_stance"]] == list(range(STEPS + 1))
    assert [m.step for m in msgs["/walker/foot_strike"]] == list(range(STEPS))
    # The controllers answer every mid-stance (they do not know which one is the last).
    assert [m.step for m in msgs["/walker/step_command"]] == list(range(STEPS + 1))
    assert [m.step for m in msgs["/walker/gait_reference"]] == list(range(STEPS + 1))
    # One torque answer accepted per tick; a few ticks are answered twice (the tags changed).
    ticks = {m.tick for m in msgs["/walker/hip_torque"]}
    js_stamps = [(m.header.stamp.sec, m.header.stamp.nanosec) for m in msgs["/walker/joint_states"]]
    assert len(ticks) == len(set(js_stamps)) == len(msgs["/clock"])
    # A joint state appears twice only if the sim re-sent it (no answer within reask_s: a
    # loaded machine, or a controller that had not yet matched the sim's first sample), and the
    # sim's last report counts each one (the CI at 979564b re-sent one).
    sim_last = diagnostics_values(msgs["/diagnostics"], "/walker/sim")[-1]
    resent = int(sim_last.get("joint states re-sent", "0"))
    assert len(js_stamps) - len(set(js_stamps)) == resent
    js = msgs["/walker/joint_states"][0]
    assert list(js.name) == ["stance_leg", "hip"] and len(js.position) == 2


def test_bag_holds_parameters_and_scenario(two_runs):
    from mcap.reader import make_reader

    bag, _ = two_runs[0]
    with next(bag.glob("*.mcap")).open("rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
        attachments = {a.name: a.data for a in reader.iter_attachments()}
        schemas = {s.name: s for s in reader.get_summary().schemas.values()}
    assert header.profile == "ros2"
    marker = schemas["visualization_msgs/msg/MarkerArray"]
    assert marker.encoding == "ros2msg"
    assert (
        b"MSG: visualization_msgs/Marker" in marker.data and b"MSG: std_msgs/Header" in marker.data
    )
    assert float(meta["parameters:/walker/dclf_controller"]["lambda"]) == 0.5
    assert meta["parameters:/walker/sim"]["mode"] == "'lockstep'"
    assert attachments["scenario.yaml"] == SCENARIO.read_bytes()


def test_stack_gives_walker_sim_numbers_and_runs_repeat_exactly(two_runs, tmp_path):
    rows = run_walker_sim(tmp_path / "sim", SCENARIO, STEPS)
    runs = [read_topics(bag) for bag, _ in two_runs]
    mids = [m.theta_dot_true for m in runs[0]["/walker/mid_stance"]]
    assert len(mids) == len(rows) == STEPS + 1
    for m, row in zip(mids, rows, strict=True):
        assert abs(m - float(row["theta_dot_mid"])) <= 1e-9
    strikes = [s.phi_before_true for s in runs[0]["/walker/foot_strike"]]
    for s, row in zip(strikes, rows, strict=False):
        assert abs(s - float(row["phi_strike"])) <= 1e-9
    # A second stack run is identical, message for message, in everything that is computed.
    for topic, fields in {
        "/walker/mid_stance": (
            "step",
            "time_dimensionless",
            "theta_dot",
            "phi",
            "phi_dot",
            "impulse_applied",
        ),
        "/walker/step_command": ("step", "phi_strike", "push_off", "v_next_predicted"),
        "/walker/foot_strike": ("step", "time_dimensionless", "phi_before", "theta_dot_after"),
        "/walker/slope_estimate": ("step", "slope", "variance"),
    }.items():
        a = [tuple(getattr(m, f) for f in fields) for m in runs[0][topic]]
        b = [tuple(getattr(m, f) for f in fields) for m in runs[1][topic]]
        assert a == b, topic
    torques = [{m.tick: m.effort for m in r["/walker/hip_torque"] if m.swing_active} for r in runs]
    assert torques[0] == torques[1]


@pytest.mark.parametrize(("exe", "arg", "name"), BAD_PARAMETERS)
def test_a_bad_parameter_stops_the_node_at_once_naming_it(exe, arg, name, tmp_path):
    from ament_index_python.packages import get_package_prefix

    path = f"{get_package_prefix('walker_ros')}/lib/walker_ros/{exe}"
    t0 = time.monotonic()
    res = subprocess.run(
        [path, "--ros-args", "-p", arg, "-p", f"bag_path:={tmp_path / 'b'}"]
        if exe == "recorder_node"
        else [path, "--ros-args", "-p", arg],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=ROOT,
    )
    assert res.returncode == 2, res.stdout + res.stderr
    assert time.monotonic() - t0 < 30
    assert f"'{name}'" in res.stderr
    assert "allowed" in res.stderr or "shipped" in res.stderr


def test_ctrl_c_on_the_launcher_stops_every_node(tmp_path, ros_graph):
    import signal

    from walker_msgs.msg import MidStance

    from walker_ros.ros import qos

    scn = write_scenario(
        tmp_path / "walk.yaml",
        "name: walk\nsteps: 200\nlambda: 0.5\nslope: 0.009\nreference: fixed\ncontrol: dclf\n",
    )
    seen: list[int] = []
    ros_graph.node.create_subscription(
        MidStance, "/walker/mid_stance", lambda m: seen.append(m.step), qos.EVENTS
    )
    bag = tmp_path / "bag"
    proc = start_stack(bag, scn)
    marker = str(tmp_path / "bag.logs")  # every node's command line names its log directory

    def ours() -> list[int]:
        pids = []
        for d in os.listdir("/proc"):
            if d.isdigit():
                try:
                    cmd = open(f"/proc/{d}/cmdline", "rb").read().decode(errors="replace")
                except OSError:
                    continue
                if marker in cmd and int(d) != proc.pid:
                    pids.append(int(d))
        return pids

    try:
        ros_graph.spin_until(lambda: seen and max(seen) >= 1, 120, "the stack walking")
        assert len(ours()) >= 6
        proc.send_signal(signal.SIGINT)  # what Ctrl-C sends to the launcher
        out, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            for pid in ours():  # leave nothing behind for the next test in this domain
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, signal.SIGKILL)
    assert proc.returncode == 130, out
    assert "interrupted" in out
    deadline = time.monotonic() + 10
    while ours() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert ours() == []
    assert (bag / "metadata.yaml").exists()  # the recorder was stopped cleanly


PROFILE = ROOT / "config" / "scenarios" / "robust_profile.yaml"


def test_the_default_walker_crosses_downhill_flat_uphill_downhill_as_walker_sim_does(tmp_path):
    # No 'reference' key: the robust walker with the shipped configuration. The simulator stops
    # at each contact, the estimator measures the ground there and the DCLF node answers with the
    # push-off; the paper's walker falls at the first drop of this profile (test_closed_loop).
    bag = tmp_path / "bag"
    res = run_stack(bag, PROFILE)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    rows = run_walker_sim(tmp_path / "sim", PROFILE)
    msgs = read_topics(bag)
    assert not msgs["/walker/fall"] and len(rows) == 29
    mids = msgs["/walker/mid_stance"]
    strikes = msgs["/walker/foot_strike"]
    assert [m.step for m in mids] == list(range(29)) and len(strikes) == 28
    for m, row in zip(mids, rows, strict=True):
        assert abs(m.theta_dot_true - float(row["theta_dot_mid"])) <= 1e-9
    for s, row in zip(strikes, rows, strict=False):
        assert abs(s.phi_before_true - float(row["phi_strike"])) <= 1e-9
        assert abs(s.push_off - float(row["push_off"])) <= 1e-9
    # one contact and one push-off answer per strike, the strike's push-off is the answer's
    contacts, answers = msgs["/walker/contact"], msgs["/walker/push_off"]
    assert [c.step for c in contacts] == [a.step for a in answers] == list(range(28))
    for c, a, s in zip(contacts, answers, strikes, strict=True):
        assert s.push_off == a.push_off and c.phi_before == s.phi_before
    # the ground changes at steps 7, 14 and 21: each first strike there is re-planned at contact
    changed = {a.step for a in answers if a.push_off != a.planned_push_off}
    assert {7, 14, 21} <= changed
    assert all(a.reason.startswith("re-planned") for a in answers if a.step in (7, 14, 21))


def test_a_graph_started_node_by_node_walks_the_launchers_walk(
    two_runs, tmp_path, launch, ros_graph
):
    """The intended ROS usage: each node with `ros2 run`, the shipped parameter files and, for
    each node that needs something from it, the same `scenario` parameter (here a shipped name) -
    no overlay. They take what they need from it (lambda, reference, the estimator's prior at the
    start slope 0.009; the recorder stores the sim's), so the run equals the launcher's to 1e-9."""
    from ament_index_python.packages import get_package_share_directory
    from stack_helpers import NODES

    from walker_ros.bag.reader import ScanResult, scan

    config = f"{get_package_share_directory('walker_ros')}/config"
    bag = tmp_path / "bag"
    scenario = ["-p", "scenario:=paper_1_push"]
    own = {
        "sim": [*scenario, "-p", f"steps:={STEPS}"],
        "recorder": ["-p", f"bag_path:={bag}"],
        "swing_controller": [],  # takes nothing from the scenario
    }
    procs = {}
    for name, (exe, params) in NODES.items():
        if name == "sim":  # as one would: the simulator once the others are up
            for other in NODES:
                if other != "sim":
                    ros_graph.wait_for_node(other, 60)
        procs[name] = launch(
            name,
            ["ros2", "run", "walker_ros", exe, "--ros-args",
             "--params-file", f"{config}/walker.yaml", "--params-file", f"{config}/{params}",
             *own.get(name, scenario)],
        )  # fmt: skip
    assert procs["sim"].proc.wait(240) == 0, procs["sim"].output()
    sim_ended = time.monotonic()
    # the README: every node ends by itself (status 0) when the simulator ends; #22: within 10 s
    # (the recorder with its bag complete) - nobody stops them here
    for name in NODES:
        left = max(0.0, HAND_START_END_S - (time.monotonic() - sim_ended))
        try:
            status = procs[name].proc.wait(left)
        except subprocess.TimeoutExpired:
            status = None
        assert status == 0, (
            f"{name} {'still running' if status is None else f'ended with status {status}'} "
            f"{HAND_START_END_S:g} s after the simulator ended:\n{procs[name].output()}"
        )
        assert "ready" in procs[name].output()
    res = ScanResult()
    for _ in scan(bag, res):
        pass
    assert res.complete and not res.damaged, res.problem
    by_hand, launcher = read_topics(bag), read_topics(two_runs[0][0])
    for topic, fields in {
        "/walker/mid_stance": ("step", "time_dimensionless", "theta_dot_true", "theta_dot"),
        "/walker/foot_strike": ("step", "time_dimensionless", "phi_before_true", "theta_dot_after"),
        "/walker/step_command": ("step", "phi_strike", "push_off", "theta_dot_ref"),
        "/walker/slope_estimate": ("step", "slope"),
    }.items():
        a = [[getattr(m, f) for f in fields] for m in by_hand[topic]]
        b = [[getattr(m, f) for f in fields] for m in launcher[topic]]
        assert len(a) == len(b) > 0, topic
        for x, y in zip(a, b, strict=True):
            assert x == pytest.approx(y, abs=1e-9, rel=0), topic
    from mcap.reader import make_reader

    with next(bag.glob("*.mcap")).open("rb") as f:  # the recorder stored the sim's scenario
        attachments = {a.name: a.data for a in make_reader(f).iter_attachments()}
    assert attachments["scenario.yaml"] == SCENARIO.read_bytes()
