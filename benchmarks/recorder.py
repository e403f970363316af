"""Recorder target: the message rate it records with no drops, against the publisher's rate.

A publisher in this process sends sensor_msgs/JointState (the stack's joint-state QoS, no
back-pressure) at a fixed rate for a few seconds; the recorder node records the topic; the bag's
count is compared with what was sent. The rate doubles until messages are lost.

The flood can outrun the middleware itself: a publish may then fail (rclpy's ``RCLError: Failed
to publish: cannot publish data``, seen here). Such a message was not sent: it is counted as
refused, the flood goes on, and the line reports it (``flood``)."""

from __future__ import annotations

import os
import signal
import subprocess
import tempfile
import time
from pathlib import Path

import yaml
from common import domain


def flood(publish, message, rate: float, seconds: float, clock=time.perf_counter):
    """Publish ``message`` at ``rate`` per second for ``seconds``; a publish the middleware
    refuses (an ``RCLError``, a RuntimeError) is counted, not raised. Returns (sent, refused,
    achieved rate of the messages sent, the first refusal's text or "")."""
    sent = refused = 0
    first = ""
    t0 = clock()
    while (now := clock()) - t0 < seconds:
        due = int((now - t0) * rate)
        while sent + refused < due:
            try:
                publish(message)
                sent += 1
            except RuntimeError as exc:  # RCLError is a RuntimeError
                refused += 1
                first = first or f"{type(exc).__name__}: {exc}"
    elapsed = clock() - t0
    return sent, refused, sent / elapsed if elapsed > 0 else 0.0, first


def _flood(rate: float, seconds: float, d: Path) -> tuple[int, int, float, int, str]:
    from ament_index_python.packages import get_package_prefix

    exe = Path(get_package_prefix("walker_ros")) / "lib" / "walker_ros" / "recorder_node"
    bag = d / f"bag_{int(rate)}"
    rec = subprocess.Popen(
        [str(exe), "--ros-args", "-p", f"bag_path:={bag}", "-p", "topics:=['/bench/flood']"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        return _publish_and_count(rec, rate, seconds, bag)
    finally:
        if rec.poll() is None:  # the run failed half-way: no recorder is left behind
            rec.kill()
            rec.wait(10)


def _publish_and_count(rec, rate: float, seconds: float, bag: Path):
    import rclpy
    from sensor_msgs.msg import JointState

    from walker_ros.ros import qos

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("bench_flood", context=ctx)
    pub = node.create_publisher(JointState, "/bench/flood", qos.CONTROL)
    deadline = time.monotonic() + 30
    while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)
    m = JointState(
        name=["stance_leg", "hip"], position=[0.1, 0.2], velocity=[0.3, 0.4], effort=[0.0, 0.0]
    )
    n, refused, achieved, why = flood(pub.publish, m, rate, seconds)
    time.sleep(2.0)
    rec.send_signal(signal.SIGINT)
    rec.wait(60)
    node.destroy_node()
    rclpy.shutdown(context=ctx)
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    got = sum(
        t["message_count"]
        for t in meta["topics_with_message_count"]
        if t["topic_metadata"]["name"] == "/bench/flood"
    )
    return n, got, achieved, refused, why


def run(report, seconds: float = 3.0) -> None:
    given = os.environ.get("ROS_DOMAIN_ID")
    os.environ["ROS_DOMAIN_ID"] = domain(51)  # rclpy.init reads it; put back below
    try:
        _run(report, seconds)
    finally:
        if given is None:
            os.environ.pop("ROS_DOMAIN_ID", None)
        else:
            os.environ["ROS_DOMAIN_ID"] = given


def _run(report, seconds: float) -> None:
    best, first_loss, detail = 0.0, None, []
    with tempfile.TemporaryDirectory() as d:
        rate = 1000.0
        while rate <= 64000:
            sent, got, achieved, refused, why = _flood(rate, seconds, Path(d))
            detail.append(
                f"{achieved:,.0f}/s: {got}/{sent}"
                + (f" ({refused} publishes refused by the middleware: {why})" if refused else "")
            )
            if got == sent:
                best = achieved
            else:
                first_loss = achieved
                break
            if achieved < 0.9 * rate:  # the publisher itself cannot go faster
                break
            rate *= 2
    report(
        "recorder: msgs/s recorded with no drop",
        f"{best:,.0f}",
        f"{first_loss:,.0f} (publisher rate that lost messages)"
        if first_loss
        else "publisher's top rate (no loss seen)",
        best / first_loss if first_loss else 1.0,
        True,
        "; ".join(detail),
    )
