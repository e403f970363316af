"""walker_ros.ros.transport: the recorder's process takes the UDP-only sibling of the shipped
Fast DDS profile, and leaves any other profile alone."""

from __future__ import annotations

from pathlib import Path

from walker_ros.ros import transport

CONFIG = Path(__file__).resolve().parents[2] / "config"


def test_the_shipped_profile_is_swapped_for_its_udp_only_sibling():
    env = {transport.PROFILES_ENV: str(CONFIG / transport.SHIPPED_PROFILE)}
    got = transport.use_udp_only(env)
    assert got == CONFIG / transport.UDP_PROFILE
    assert env[transport.PROFILES_ENV] == str(CONFIG / transport.UDP_PROFILE)
    text = got.read_text()
    assert "<type>SHM</type>" not in text and "<address>127.0.0.1</address>" in text
    assert "<useBuiltinTransports>false</useBuiltinTransports>" in text


def test_a_profile_of_your_own_or_none_is_left_alone(tmp_path):
    own = tmp_path / "mine.xml"
    own.write_text("<dds/>")
    for env in ({transport.PROFILES_ENV: str(own)}, {}, {transport.PROFILES_ENV: ""}):
        before = dict(env)
        assert transport.use_udp_only(env) is None
        assert env == before


def test_no_sibling_no_change(tmp_path):
    shipped = tmp_path / transport.SHIPPED_PROFILE
    shipped.write_text("<dds/>")
    env = {transport.PROFILES_ENV: str(shipped)}
    assert transport.use_udp_only(env) is None
    assert env[transport.PROFILES_ENV] == str(shipped)
