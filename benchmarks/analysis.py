"""Analysis targets: a 10,000-step bag analysed (tables and plots) in under 20 s, and with the
walk's GIF in under a minute.

The bag is synthesised with the package's own writer: the mid-stance, strike, reference, command,
estimate and terrain messages of a 10,000-step run of the fast loop, and 115 joint states per step
(the 200 Hz rate of the stack), serialized with rclpy - the joint states with sim_node's own
serializer, the bytes a recorded run holds."""

from __future__ import annotations

import math
import subprocess
import tempfile
import time
from pathlib import Path


def make_bag(path: Path, steps: int = 10_000, ticks_per_step: int = 115) -> int:
    from rclpy.serialization import serialize_message
    from walker_msgs.msg import (
        FootStrike,
        GaitReference,
        MidStance,
        SlopeEstimate,
        StepCommand,
        Terrain,
    )

    from walker_ros.bag.metadata import qos_dict
    from walker_ros.bag.writer import BagWriter
    from walker_ros.core.control.dclf import lyapunov
    from walker_ros.core.dynamics.state import WalkerState
    from walker_ros.core.gait.poincare import passive_gait
    from walker_ros.core.sim import fast_loop
    from walker_ros.core.sim.sensors import SiJoints
    from walker_ros.ros.convert import joint_state_bytes

    slope = 0.009
    g = passive_gait(slope)
    run = fast_loop.walk(g.theta_dot_mid, g.theta_dot_mid, g.phi_strike, slope, 0.5, steps, 0.03)
    w = BagWriter(path)
    q = [qos_dict("reliable", "transient_local", 10)]
    topics = {
        "/walker/mid_stance": MidStance,
        "/walker/foot_strike": FootStrike,
        "/walker/gait_reference": GaitReference,
        "/walker/step_command": StepCommand,
        "/walker/slope_estimate": SlopeEstimate,
        "/walker/terrain": Terrain,
    }
    for t, cls in topics.items():
        w.add_topic(t, cls.__module__.split(".")[0] + "/msg/" + cls.__name__, q)
    # the joint states as sim_node serializes them (its own layout: slope frame, two joints)
    w.add_topic("/walker/joint_states", "sensor_msgs/msg/JointState", q)
    dt = math.sqrt(9.81) / 200
    step_time = ticks_per_step * dt
    ns = 0
    si = SiJoints.of_robot(1.0, 9.81, 0.1)
    n = 0
    w.write("/walker/slope_estimate", ns, serialize_message(SlopeEstimate(step=-1, slope=slope)))
    for k in range(steps + 1):
        t_mid = k * step_time
        td = run.theta_dot_mid[k]
        w.write("/walker/terrain", ns, serialize_message(Terrain(step=k, slope=slope)))
        w.write(
            "/walker/mid_stance",
            ns,
            serialize_message(
                MidStance(
                    step=k,
                    time_dimensionless=t_mid,
                    theta_dot=td,
                    theta_dot_true=td,
                    phi=0.3,
                    phi_dot=0.1,
                )
            ),
        )
        w.write(
            "/walker/gait_reference",
            ns,
            serialize_message(
                GaitReference(
                    step=k, mode="tracking", theta_dot_ref=g.theta_dot_mid, phi_ref=g.phi_strike
                )
            ),
        )
        if k == steps:
            break
        phi = run.phi_strike[k]
        # a command as the DCLF node sends it: its lambda and eq. 13's V prediction
        v_k = lyapunov(td, g.theta_dot_mid)
        command = StepCommand(
            step=k,
            phi_strike=phi,
            theta_dot_mid=td,
            theta_dot_ref=g.theta_dot_mid,
            dclf_lambda=0.5,
            v_k=v_k,
            v_next_predicted=0.5 * v_k,
            slope_est=slope,
        )
        w.write("/walker/step_command", ns, serialize_message(command))
        for i in range(ticks_per_step):
            ns = int((k * ticks_per_step + i) * 5e6)
            s = i / ticks_per_step
            state = WalkerState(0.5 * phi * s, 0.0, 0.3 + (phi - 0.3) * s, 0.0)
            w.write("/walker/joint_states", ns, joint_state_bytes(ns, state, 0.0, si))
            n += 1
        w.write(
            "/walker/foot_strike",
            ns,
            serialize_message(
                FootStrike(
                    step=k,
                    time_dimensionless=t_mid + 0.99 * step_time,
                    phi_before=phi,
                    phi_before_true=phi,
                    min_foot_clearance=0.001,
                )
            ),
        )
        w.write("/walker/slope_estimate", ns, serialize_message(SlopeEstimate(step=k, slope=slope)))
    w.close()
    return n


def scan_rates(bag: Path, repeats: int = 3) -> tuple[float, float, float, int]:
    """Messages per second (best of ``repeats``) through the package's CRC-verifying scanner,
    mcap's stream reader without CRCs (what the bag reader used before), and mcap's reader with
    CRC validation, over the same file."""
    from mcap.reader import make_reader
    from mcap.records import Message
    from mcap.stream_reader import StreamReader

    from walker_ros.bag.reader import ScanResult, mcap_file, scan

    path = mcap_file(bag)

    def ours() -> int:
        return sum(1 for _ in scan(path, ScanResult()))

    def stream() -> int:
        with path.open("rb") as f:
            return sum(1 for r in StreamReader(f).records if isinstance(r, Message))

    def validating() -> int:
        with path.open("rb") as f:
            return sum(1 for _ in make_reader(f, validate_crcs=True).iter_messages())

    rates, counts = [], set()
    for fn in (ours, stream, validating):
        best = float("inf")
        for _ in range(repeats):
            t0 = time.perf_counter()
            counts.add(fn())
            best = min(best, time.perf_counter() - t0)
        rates.append(best)
    assert len(counts) == 1, counts  # all three read the same messages
    n = counts.pop()
    return n / rates[0], n / rates[1], n / rates[2], n


def _walker_analyze(bag: Path, out: Path, *extra: str) -> float:
    """Wall seconds of ``walker_analyze BAG --out OUT`` as a user runs it: its own process
    (interpreter start and imports included), the installed command."""
    from ament_index_python.packages import get_package_prefix

    exe = Path(get_package_prefix("walker_ros")) / "lib" / "walker_ros" / "walker_analyze"
    t0 = time.perf_counter()
    subprocess.run(
        [str(exe), str(bag), "--out", str(out), "--quiet", *extra],
        check=True, stdout=subprocess.DEVNULL,
    )  # fmt: skip
    return time.perf_counter() - t0


def run(report) -> None:
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        ticks = make_bag(Path(d) / "bag")
        made = time.perf_counter() - t0
        ours, stream, validating, n = scan_rates(Path(d) / "bag")
        report(
            "bag scan with every CRC checked, messages/s",
            f"{ours:,.0f}",
            f"{stream:,.0f} mcap stream reader, no CRCs",
            ours / stream,
            ours >= 0.8 * stream,
            f"{n:,} messages; mcap's reader with CRCs: {validating:,.0f}/s",
        )
        plain = _walker_analyze(Path(d) / "bag", Path(d) / "out", "--no-gif")
        steps = sum(1 for _ in open(Path(d) / "out" / "steps.csv")) - 1
        assert steps == 10_001, steps
        took = _walker_analyze(Path(d) / "bag", Path(d) / "out-gif")
        assert (Path(d) / "out-gif" / "walk.gif").stat().st_size > 0
    report(
        "analysis: 10,000-step bag, tables + plots (`walker_analyze --no-gif`)",
        f"{plain:.1f} s",
        "20 s (target)",
        plain / 20.0,
        plain < 20.0,
        f"{ticks:,} joint states as sim_node writes them, the command in its own process; "
        f"bag written in {made:.0f} s",
    )
    report(
        "analysis: 10,000-step bag, tables + plots + GIF",
        f"{took:.1f} s",
        "60 s (target)",
        took / 60.0,
        took < 60.0,
        "the same bag and command, the walk's GIF rendered too",
    )
