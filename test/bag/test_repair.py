"""walker_bag repair's core: it never changes or deletes the original, writes the recovered bag
beside it, keeps every message whose chunk CRC checks, reports what was lost per topic, refuses a
bag still being recorded, and never overwrites anything. The recovered bag is checked with two
independent readers: the mcap package's reader with CRC validation, and rosbags."""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import textwrap

import pytest
import yaml
from conftest import ROOT
from helpers.bags import chunk_spans, mcap_messages, write_bag

from walker_ros import exit_codes
from walker_ros.bag.lock import LOCK_NAME, lock_state
from walker_ros.bag.reader import mcap_file
from walker_ros.bag.repair import RepairRefused, default_out, repair
from walker_ros.bag.writer import BagWriter


def _digest(directory) -> dict[str, str]:
    return {
        p.name: hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(directory.iterdir())
        if p.is_file()
    }


def _rosbags_messages(bag) -> list[tuple[str, int, bytes]]:
    from rosbags.highlevel import AnyReader

    with AnyReader([bag]) as reader:
        return [(c.topic, t, bytes(raw)) for c, t, raw in reader.messages()]


@pytest.fixture
def bag(tmp_path):
    b = tmp_path / "bag"
    write_bag(b).close()
    return b


def _damage_middle(bag) -> tuple[int, int]:
    """Flip 16 bytes in the middle of the bag's file; the chunk they hit (first, last log time)."""
    path = mcap_file(bag)
    spans = chunk_spans(path)
    data = bytearray(path.read_bytes())
    at = len(data) // 2
    data[at : at + 16] = bytes(b ^ 0xA5 for b in data[at : at + 16])
    path.write_bytes(bytes(data))
    hit = next(s for s in spans if s[0] <= at < s[0] + s[1])
    return hit[2], hit[3]


def test_repair_of_a_damaged_bag_keeps_every_verified_message_and_leaves_the_original(bag):
    before_msgs = mcap_messages(mcap_file(bag))
    t0, t1 = _damage_middle(bag)
    before = _digest(bag)
    rep = repair(bag)
    assert _digest(bag) == before  # the original directory, byte for byte
    assert rep.out_dir == bag.with_name("bag.repaired") and rep.out_file.exists()
    expected = [m for m in before_msgs if not t0 <= m.log_time <= t1]
    got = mcap_messages(rep.out_file)  # raises on any CRC error
    assert got == expected
    assert _rosbags_messages(rep.out_dir) == [(m.topic, m.log_time, m.data) for m in expected]
    lost = [m for m in before_msgs if t0 <= m.log_time <= t1]
    assert rep.lost_messages == len(lost) and rep.exit_code == exit_codes.DATA_DAMAGED
    clock_lost = [m.log_time for m in lost if m.topic == "/clock"]
    span = rep.lost["/clock"]
    assert (span.count, span.first_ns, span.last_ns) == (
        len(clock_lost),
        min(clock_lost),
        max(clock_lost),
    )
    meta = yaml.safe_load((rep.out_dir / "metadata.yaml").read_text())
    info = meta["rosbag2_bagfile_information"]
    assert info["message_count"] == len(expected)
    assert "lost 400" in info["custom_data"]["repair"]


def test_repair_of_a_killed_recording_recovers_every_flushed_chunk(tmp_path):
    """A recorder killed with -9 mid-write: the file ends in a chunk cut short, no summary, no
    metadata.yaml, a lock file nobody holds. Everything flushed is recovered, exit OK."""
    bag = tmp_path / "bag"
    script = textwrap.dedent(
        f"""
        import os, signal, sys
        sys.path[:0] = [{str(ROOT / "test")!r}, {str(ROOT)!r}]
        from helpers.bags import write_bag
        w = write_bag(__import__("pathlib").Path({str(bag)!r}), ticks=1000)
        w._f.write(b"\\x06" + (5000).to_bytes(8, "little") + b"\\x00" * 700)  # a cut chunk
        os.kill(os.getpid(), signal.SIGKILL)
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], cwd=ROOT, timeout=60)
    assert proc.returncode == -signal.SIGKILL
    assert (bag / LOCK_NAME).exists() and not (bag / "metadata.yaml").exists()
    state = lock_state(bag)
    assert state.stale and not state.held
    rep = repair(bag)
    assert rep.messages == 2000 and rep.lost_messages == 0 and rep.exit_code == exit_codes.OK
    assert any("cut short" in p for p in rep.problems)
    assert len(mcap_messages(rep.out_file)) == 2000
    assert len(_rosbags_messages(rep.out_dir)) == 2000


def test_repair_refuses_a_bag_that_is_still_being_recorded(tmp_path):
    bag = tmp_path / "live"
    w = write_bag(bag)  # open: the writer holds the lock
    w.flush()
    before = _digest(bag)
    with pytest.raises(RepairRefused, match="still recording") as exc:
        repair(bag)
    assert exc.value.code == exit_codes.BAG_IN_USE
    assert not default_out(bag).exists() and _digest(bag) == before
    w.write("/clock", 2_000_000_000_000_000_000, b"\x00\x01\x00\x00" + bytes(8))
    w.close()  # the recording goes on to its end, untouched
    assert not (bag / LOCK_NAME).exists()
    assert len(mcap_messages(mcap_file(bag))) == 6001
    assert repair(bag).messages == 6001


def test_repair_never_overwrites_anything(bag, tmp_path):
    first = repair(bag)
    kept = _digest(first.out_dir)
    with pytest.raises(RepairRefused, match="exists") as exc:
        repair(bag)
    assert exc.value.code == exit_codes.BAD_INPUT and _digest(first.out_dir) == kept
    with pytest.raises(RepairRefused, match="inside the original"):
        repair(bag, bag / "sub")
    other = repair(bag, tmp_path / "elsewhere")
    assert other.messages == first.messages == 6000


def test_repair_of_a_file_that_is_not_mcap_writes_nothing(tmp_path):
    for name, data in (("empty.mcap", b""), ("random.mcap", os.urandom(50_000))):
        path = tmp_path / name
        path.write_bytes(data)
        with pytest.raises(RepairRefused, match="nothing written") as exc:
            repair(path)
        assert exc.value.code == exit_codes.BAD_INPUT
        assert path.read_bytes() == data
        assert set(os.listdir(tmp_path)) <= {"empty.mcap", "random.mcap"}  # no output, no temp


def test_metadata_yaml_that_claims_more_than_the_file_is_reported_as_lost(bag):
    """The issue: a repair under a running recorder left metadata.yaml claiming 160,942 messages
    and a file with 46,104. Counts are checked against the file."""
    path = mcap_file(bag)
    data = path.read_bytes()
    spans = chunk_spans(path)
    path.write_bytes(data[: spans[5][0]])  # five chunks left; metadata.yaml still claims 6000
    rep = repair(bag)
    assert rep.messages == 2000 and rep.lost_messages == 4000
    assert any("metadata.yaml says 3000 messages on /clock" in p for p in rep.problems)
    assert rep.exit_code == exit_codes.DATA_DAMAGED


def test_the_lock_is_held_while_writing_and_gone_after_close(tmp_path):
    w = BagWriter(tmp_path / "b")
    state = lock_state(tmp_path / "b")
    assert state.held and state.pid == os.getpid()
    w.close()
    assert not (tmp_path / "b" / LOCK_NAME).exists()
    assert not lock_state(tmp_path / "b").held


def _damaged_metadata(bag, kind: str) -> None:
    meta = bag / "metadata.yaml"
    good = meta.read_bytes()
    meta.unlink()
    if kind == "fifo":
        os.mkfifo(meta)
    elif kind == "directory":
        meta.mkdir()
    else:
        meta.write_bytes(
            {
                "nul": b"\x00\x00rosbag2\x00",
                "nul inside": good[:40] + b"\x00" + good[40:],
                "not yaml": b"{{{: [",
                "a list": b"- 1\n- 2\n",
                "text": b"hello",
                "wrong shape": b"rosbag2_bagfile_information:\n  topics_with_message_count: [5]\n"
                b"  custom_data: [1]\n",
                "5001 digits": b"rosbag2_bagfile_information: {x: " + b"1" * 5001 + b"}\n",
                "a key twice": good + b"rosbag2_bagfile_information: {}\n",
                "not utf-8": b"\xff\xfe\x00",
            }[kind]
        )


METADATA_DAMAGE = ["nul", "nul inside", "not yaml", "a list", "text", "wrong shape",
                   "5001 digits", "a key twice", "not utf-8", "fifo", "directory"]  # fmt: skip


@pytest.mark.parametrize("kind", METADATA_DAMAGE)
def test_a_damaged_metadata_yaml_is_reported_in_a_line_never_a_crash(tmp_path, kind):
    """The issue: NUL bytes in metadata.yaml gave "internal error (a bug)", status 1, in info and
    repair. Now info names the file as a problem (status 5: the bag is damaged) and repair
    recovers every message with a note; neither waits on a FIFO."""
    bag = tmp_path / "bag"
    write_bag(bag, ticks=200).close()
    _damaged_metadata(bag, kind)
    expected = ((["info", bag], exit_codes.DATA_DAMAGED), (["repair", bag], exit_codes.OK))
    for argv, status in expected:
        p = subprocess.run(
            [sys.executable, "-m", "walker_ros.cli.bag", *map(str, argv)],
            capture_output=True, text=True, cwd=ROOT, timeout=120,
        )  # fmt: skip
        assert p.returncode == status, (argv, p.stdout + p.stderr)
        assert "internal error" not in p.stderr and "Traceback" not in p.stderr, p.stderr
        said = [line for line in p.stdout.splitlines() if "problem:" in line or "note:" in line]
        assert len(said) == 1 and "metadata.yaml" in said[0], p.stdout


def test_repair_of_the_mcap_file_of_a_bag_writes_beside_the_bag_never_inside(tmp_path):
    """The issue: ``walker_bag repair BAG/x.mcap`` wrote BAG/x.repaired/ inside the bag."""
    bag = tmp_path / "bag"
    write_bag(bag, ticks=200).close()
    inside_before = sorted(p.name for p in bag.iterdir())
    src = mcap_file(bag)
    assert default_out(src) == tmp_path / "bag.repaired"
    rep = repair(src)
    assert rep.out_dir == tmp_path / "bag.repaired" and rep.out_dir.is_dir()
    assert sorted(p.name for p in bag.iterdir()) == inside_before  # nothing new in the bag
    with pytest.raises(RepairRefused, match="inside the original bag") as refused:
        repair(src, bag / "x.repaired")
    assert refused.value.code == exit_codes.BAD_INPUT
    assert sorted(p.name for p in bag.iterdir()) == inside_before
    # an MCAP file on its own (no bag around it) is still repaired beside itself
    alone = tmp_path / "alone"
    alone.mkdir()
    (alone / "x.mcap").write_bytes(src.read_bytes())
    assert default_out(alone / "x.mcap") == alone / "x.repaired"
