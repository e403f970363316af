"""The `ros2` verbs of this PyPI set-up (walker_ros.cli.ros2_verbs, which the shim hands every
verb but `run` to), in process, against a small rclpy publisher this test starts (a node of its
own context, publishing std_msgs/String at a known rate): topic list shows it, echo --once prints
its fields, hz reports a rate near the published one, node list shows the node."""

from __future__ import annotations

import threading

import pytest

from walker_ros import exit_codes
from walker_ros.cli import ros2_verbs

RATE_HZ = 20.0


@pytest.fixture(scope="module")
def publisher():
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from std_msgs.msg import String

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("verbs_talker", namespace="/verbs_test", context=ctx)
    pub = node.create_publisher(String, "chatter", 10)
    sent = [0]

    def tick() -> None:
        sent[0] += 1
        pub.publish(String(data=f"hello {sent[0]}"))

    node.create_timer(1.0 / RATE_HZ, tick)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    stop = threading.Event()
    thread = threading.Thread(target=lambda: [ex.spin_once(0.05) for _ in iter(stop.is_set, True)])
    thread.start()
    yield "/verbs_test/chatter"
    stop.set()
    thread.join(10)
    ex.shutdown()
    node.destroy_node()
    rclpy.shutdown(context=ctx)


def _until(capsys, argv: list[str], wanted, tries: int = 5) -> str:
    """Run a listing verb until ``wanted(out)`` (discovery may take a few seconds here)."""
    out = ""
    for _ in range(tries):
        assert ros2_verbs.main(argv) == 0
        out = capsys.readouterr().out
        if wanted(out):
            return out
    return out


def test_topic_list_shows_the_topic_and_its_type(publisher, capsys):
    out = _until(capsys, ["topic", "list", "-t"], lambda o: publisher in o)
    assert f"{publisher} [std_msgs/msg/String]" in out.splitlines(), out
    plain = _until(capsys, ["topic", "list"], lambda o: publisher in o)
    assert publisher in plain.splitlines() and "[" not in plain


def test_node_list_shows_the_node_and_not_its_own(publisher, capsys):
    out = _until(capsys, ["node", "list"], lambda o: "/verbs_test/verbs_talker" in o)
    names = out.splitlines()
    assert "/verbs_test/verbs_talker" in names, out
    assert names == sorted(names) and not any("_ros2_walker" in n for n in names)


def test_topic_info_counts_the_publisher_and_verbose_names_its_node(publisher, capsys):
    assert ros2_verbs.main(["topic", "info", publisher, "--spin-time", "10"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "Type: std_msgs/msg/String" and "Publisher count: 1" in out, out
    assert ros2_verbs.main(["topic", "info", publisher, "-v", "--spin-time", "10"]) == 0
    text = capsys.readouterr().out
    assert "Node name: verbs_talker" in text and "Endpoint type: PUBLISHER" in text, text
    assert "Reliability: RELIABLE" in text


def test_echo_once_prints_the_fields_as_yaml(publisher, capsys):
    import yaml

    assert ros2_verbs.main(["topic", "echo", publisher, "--once", "--spin-time", "10",
                            "--timeout", "30"]) == 0  # fmt: skip
    out = capsys.readouterr().out
    assert out.rstrip().endswith("---"), out
    msg = yaml.safe_load(out.rstrip().removesuffix("---"))
    assert set(msg) == {"data"} and msg["data"].startswith("hello "), out


def test_echo_prints_nested_fields_like_ros2cli():
    from sensor_msgs.msg import JointState

    js = JointState(name=["theta", "phi"], position=[0.25, -0.5])
    js.header.stamp.sec = 3
    text = ros2_verbs.message_yaml(js)
    assert "header:\n  stamp:\n    sec: 3\n    nanosec: 0\n  frame_id: ''\n" in text, text
    assert "name:\n- theta\n- phi\nposition:\n- 0.25\n- -0.5\nvelocity: []\n" in text, text


def test_hz_reports_a_rate_near_the_published_one(publisher, capsys):
    assert ros2_verbs.main(["topic", "hz", publisher, "--reports", "3", "--spin-time", "10"]) == 0
    lines = capsys.readouterr().out.splitlines()
    rates = [float(x.split(":")[1]) for x in lines if x.startswith("average rate:")]
    assert len(rates) == 3, lines
    assert RATE_HZ / 3 < rates[-1] < RATE_HZ * 3, lines  # loose: the machine may be loaded
    stats = [x for x in lines if x.startswith("\tmin:")]
    assert stats and "max:" in stats[-1] and "std dev:" in stats[-1] and "window:" in stats[-1]


def test_rate_report_is_the_mean_interval_and_its_spread():
    text = ros2_verbs.rate_report([0.0, 0.1, 0.3, 0.4])
    assert text is not None
    first, second = text.splitlines()
    assert first == f"average rate: {3 / 0.4:.3f}"
    assert "min: 0.100s max: 0.200s" in second and "window: 4" in second
    assert ros2_verbs.rate_report([1.0]) is None


def test_pkg_executables_lists_the_walker_tools(capsys):
    assert ros2_verbs.main(["pkg", "executables", "walker_ros"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert "walker_ros sim_node" in lines and "walker_ros walker_push" in lines, lines
    assert lines == sorted(lines)
    assert ros2_verbs.main(["pkg", "executables", "no_such_package"]) == 1


def test_an_unknown_verb_gets_one_line_naming_the_verbs(capsys):
    for argv in (["bag", "info", "x"], ["doctor"], ["topic", "pub", "/x"]):
        assert ros2_verbs.main(argv) == exit_codes.BAD_INPUT
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1, err
        assert ("run, pkg, node, topic, param" in err[0]) or ("list, info, echo, hz" in err[0])
    assert ros2_verbs.main(["bag", "play", "x"]) == exit_codes.BAD_INPUT
    assert "walker_replay" in capsys.readouterr().err


def test_param_is_walker_param(capsys):
    with pytest.raises(SystemExit) as stop:
        ros2_verbs.main(["param", "bogus", "/walker/sim"])
    assert stop.value.code == exit_codes.BAD_INPUT
    assert capsys.readouterr().err.startswith("walker_param: error:")
