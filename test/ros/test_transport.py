"""walker_ros.ros.transport: the recorder's process takes the recorder's sibling of the shipped
Fast DDS profile (a 30 s shared-memory health check), and leaves any other profile alone."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from walker_ros.ros import transport

CONFIG = Path(__file__).resolve().parents[2] / "config"
NS = "{http://www.eprosima.com}"


def _descriptors(path: Path) -> dict[str, dict[str, str]]:
    """Each transport descriptor of a profile: its id -> {tag: text} of its leaf settings."""
    root = ET.parse(path).getroot()
    out = {}
    for desc in root.iter(f"{NS}transport_descriptor"):
        leaves = {el.tag[len(NS) :]: (el.text or "").strip() for el in desc if len(el) == 0}
        out[leaves["transport_id"]] = leaves
    return out


def _without_descriptors(path: Path) -> str:
    """The profile's XML with its transport descriptors taken out (comments are not kept)."""
    root = ET.parse(path).getroot()
    for parent in root.iter():
        for child in list(parent):
            if child.tag == f"{NS}transport_descriptors":
                parent.remove(child)
    return ET.tostring(root, encoding="unicode")


def test_the_recorder_profile_is_the_shipped_one_with_a_30_s_shm_health_check_only():
    shipped = CONFIG / transport.SHIPPED_PROFILE
    recorder = CONFIG / transport.RECORDER_PROFILE
    ours, theirs = _descriptors(recorder), _descriptors(shipped)
    shm = next(k for k, v in ours.items() if v["type"] == "SHM")
    assert ours[shm].pop("healthy_check_timeout_ms") == str(transport.RECORDER_SHM_HEALTH_CHECK_MS)
    assert "healthy_check_timeout_ms" not in theirs[shm]  # the other nodes: Fast DDS's 1 s
    assert ours == theirs
    # the rest (participant, writer profiles) as shipped: the two files cannot drift apart
    assert _without_descriptors(recorder) == _without_descriptors(shipped)


def test_the_shipped_profile_is_swapped_for_the_recorder_sibling():
    env = {transport.PROFILES_ENV: str(CONFIG / transport.SHIPPED_PROFILE)}
    assert not transport.recorder_profile_in_force(env)
    got = transport.use_recorder_profile(env)
    assert got == CONFIG / transport.RECORDER_PROFILE
    assert env[transport.PROFILES_ENV] == str(CONFIG / transport.RECORDER_PROFILE)
    assert transport.recorder_profile_in_force(env)


def test_a_profile_of_your_own_or_none_is_left_alone(tmp_path):
    own = tmp_path / "mine.xml"
    own.write_text("<dds/>")
    for env in ({transport.PROFILES_ENV: str(own)}, {}, {transport.PROFILES_ENV: ""}):
        before = dict(env)
        assert transport.use_recorder_profile(env) is None
        assert env == before
        assert not transport.recorder_profile_in_force(env)


def test_no_sibling_no_change(tmp_path):
    shipped = tmp_path / transport.SHIPPED_PROFILE
    shipped.write_text("<dds/>")
    env = {transport.PROFILES_ENV: str(shipped)}
    assert transport.use_recorder_profile(env) is None
    assert env[transport.PROFILES_ENV] == str(shipped)
