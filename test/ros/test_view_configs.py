"""The shipped RViz config and Foxglove layout name topics the stack publishes, in the frame the
markers use, and message fields those topics' types have."""

from __future__ import annotations

import json
import re

import yaml
from conftest import ROOT

from walker_ros.bag.schema import field_types, split_type
from walker_ros.ros import markers, qos


def _fields(type_name: str) -> dict[str, str]:
    """Field name -> type of a message type's own .msg text."""
    from ament_index_python.packages import get_package_share_directory

    pkg, name = split_type(type_name)
    text = open(f"{get_package_share_directory(pkg)}/msg/{name}.msg").read()
    out = {}
    for line in text.splitlines():
        tokens = line.split("#", 1)[0].split()
        if len(tokens) >= 2 and "=" not in tokens[1] and "=" not in tokens[0]:
            out[tokens[1]] = tokens[0]
    assert field_types(text, pkg) is not None
    return out


def test_rviz_config_shows_the_markers_in_their_frame():
    cfg = yaml.safe_load((ROOT / "config" / "walker.rviz").read_text())
    vm = cfg["Visualization Manager"]
    assert vm["Global Options"]["Fixed Frame"] == markers.FRAME
    shown = [d for d in vm["Displays"] if d["Class"] == "rviz_default_plugins/MarkerArray"]
    assert [d["Topic"]["Value"] for d in shown] == ["/walker/markers"]
    assert "/walker/markers" in qos.WALKER_TOPICS


def test_foxglove_layout_plots_fields_the_topics_have():
    layout = json.loads((ROOT / "config" / "foxglove" / "walker_layout.json").read_text())
    paths = [p["value"] for c in layout["configById"].values() for p in c.get("paths", [])]
    paths += [c["topicPath"] for c in layout["configById"].values() if "topicPath" in c]
    assert len(paths) >= 10
    for path in paths:
        m = re.fullmatch(r"(/[a-z_/]+?)(?:\.([a-z_]+)(\[\d+\])?)?", path)
        assert m, path
        topic, field, _ = m.groups()
        assert topic in qos.WALKER_TOPICS, path
        if field:
            assert field in _fields(qos.WALKER_TOPICS[topic][0]), path
    assert "/walker/markers" in json.dumps(layout["configById"]["3D!walker"])


def test_both_are_installed_under_share():
    from ament_index_python.packages import get_package_share_directory

    share = get_package_share_directory("walker_ros")
    for rel in ("config/walker.rviz", "config/foxglove/walker_layout.json"):
        assert open(f"{share}/{rel}").read() == (ROOT / rel).read_text(), rel


def test_the_view_and_the_recorder_use_one_list_of_every_topic_of_the_stack():
    """walker_view served 15 of the 17 recorded topics (no /walker/contact, /walker/push_off):
    every topic name qos.py defines is in qos.WALKER_TOPICS (but the recorder's own reports,
    its progress and its matched writers, which it never records), and view_node takes its topics
    from there without importing the recorder."""
    import subprocess
    import sys

    from conftest import ROOT

    from walker_ros.ros import qos

    names = {
        v
        for k, v in vars(qos).items()
        if k.isupper()
        and isinstance(v, str)
        and k not in ("NAMESPACE", "RECORDED_CLOCK", "MATCHED_WRITERS")
    }
    assert {"contact", "push_off", "/clock"} <= names
    assert {qos._abs(n) for n in names} == set(qos.WALKER_TOPICS)
    for topic, (type_name, _profile) in qos.WALKER_TOPICS.items():
        assert qos.msg_class(type_name).__name__ == type_name.rsplit("/", 1)[1], topic
    code = (
        "import sys, walker_ros.ros.nodes.view_node as v; "
        "assert 'walker_ros.ros.nodes.recorder_node' not in sys.modules, "
        "'view imports the recorder'"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0, p.stderr
