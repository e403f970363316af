"""Recovering a bag into a new one, never touching the original (like rosbag2's ``reindex``).

``repair(bag)`` reads the bag's MCAP file with the verifying scanner (``reader.scan``): every
chunk whose CRC checks is kept, damaged regions are skipped and reported with what they held,
a file cut short is read up to its last whole record. What was kept - messages with their
schema, channel (and offered QoS), times and sequence numbers, the metadata records and
attachments - is written into a new bag directory beside the original (``<bag>.repaired``, or
``out``) with a complete summary, CRCs and ``metadata.yaml``. It is written under a temporary name
and renamed into place only after it has been read back by two independent readers (this
scanner, and the ``mcap`` package's reader with CRC validation) and found to hold exactly what
was kept. The original file and directory are only read.

Refused: a bag whose recorder still holds its lock (``lock.py``: the file is still growing),
an output path that exists (nothing is ever overwritten) or lies inside the original bag (also
when the bag is given as its MCAP file: the default output is then beside the bag), and a
file that holds no MCAP data (nothing is written).
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path

from mcap.writer import CompressionType, Writer

from walker_ros import exit_codes
from walker_ros.bag.lock import LOCK_NAME, lock_state
from walker_ros.bag.metadata import (
    TopicInfo,
    bag_metadata,
    claimed_counts,
    count_problems,
    read_metadata,
    write_metadata,
)
from walker_ros.bag.reader import ScanResult, mcap_file, scan
from walker_ros.bag.records import Span

LIBRARY = "walker_ros bag repair"


class RepairRefused(Exception):
    """Repair did not write anything; ``code`` is the exit status to use."""

    def __init__(self, message: str, code: int) -> None:
        super().__init__(message)
        self.code = code


@dataclass
class RepairReport:
    source: Path  # the original MCAP file (unchanged)
    out_dir: Path  # the recovered bag
    out_file: Path
    messages: int  # messages in the recovered bag
    kept: dict[str, Span] = field(default_factory=dict)
    lost: dict[str, Span] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)  # what was wrong with the original
    notes: list[str] = field(default_factory=list)
    first_ns: int | None = None
    damaged: bool = False  # regions were skipped, or bytes outside the chunks failed the CRC

    @property
    def lost_messages(self) -> int:
        return sum(s.count for s in self.lost.values())

    @property
    def exit_code(self) -> int:
        """OK if nothing was damaged or is known to be lost (a file cut short by a kill, or one
        without its summary, is recovered whole up to the cut), DATA_DAMAGED otherwise."""
        bad = self.damaged or self.lost_messages > 0
        return exit_codes.DATA_DAMAGED if bad else exit_codes.OK


def enclosing_bag(bag: Path) -> Path | None:
    """The bag directory ``bag`` is or lies in: the directory itself, or for an MCAP file the
    directory holding it when that is a bag (it has a ``metadata.yaml`` or a recorder's lock);
    None for a file on its own."""
    bag = Path(bag)
    if bag.is_dir():
        return bag
    parent = bag.parent
    for marker in ("metadata.yaml", LOCK_NAME):
        if (parent / marker).exists() or (parent / marker).is_symlink():
            return parent
    return None


def default_out(bag: Path) -> Path:
    """``runs/bag`` -> ``runs/bag.repaired``; ``runs/bag/x_0.mcap`` (a file in a bag) ->
    ``runs/bag.repaired`` too, beside the bag and never inside it; ``dir/x.mcap`` (a file on its
    own) -> ``dir/x.repaired``."""
    bag = Path(bag)
    base = enclosing_bag(bag) or bag.with_suffix("")
    return base.with_name(base.name + ".repaired")


def _inside(path: Path, parent: Path) -> bool:
    try:
        path.resolve().relative_to(parent.resolve())
        return True
    except ValueError:
        return False


def repair(bag: Path, out: Path | None = None) -> RepairReport:
    bag = Path(bag)
    try:
        src = mcap_file(bag)
    except (FileNotFoundError, ValueError) as exc:
        raise RepairRefused(str(exc), exit_codes.BAD_INPUT) from None
    bag_dir = bag if bag.is_dir() else bag.parent
    state = lock_state(bag_dir)
    if state.held:
        raise RepairRefused(
            f"{bag}: {state.describe()}; repair it after the recording has stopped "
            "(nothing written)",
            exit_codes.BAG_IN_USE,
        )
    out = Path(out) if out is not None else default_out(bag)
    if out.exists() or out.is_symlink():
        raise RepairRefused(
            f"{out} exists: repair never overwrites anything; give another --out",
            exit_codes.BAD_INPUT,
        )
    original = enclosing_bag(bag)
    if original is not None and _inside(out, original):
        raise RepairRefused(
            f"{out} is inside the original bag {original}; give a path outside it",
            exit_codes.BAD_INPUT,
        )
    if not out.parent.is_dir():
        raise RepairRefused(f"{out.parent} is not a directory", exit_codes.BAD_INPUT)
    tmp = out.with_name(f".{out.name}.partial-{os.getpid()}")
    tmp.mkdir()
    try:
        report = _write(src, bag_dir if bag.is_dir() else None, tmp, out)
        os.rename(tmp, out)  # fails if out appeared meanwhile (a non-empty directory)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return report


def _write(src: Path, bag_dir: Path | None, tmp: Path, out: Path) -> RepairReport:
    res = ScanResult()
    file_name = f"{out.name}_0.mcap"
    topics: dict[int, TopicInfo] = {}
    start, end = None, 0
    with (tmp / file_name).open("wb") as f:
        w = Writer(f, compression=CompressionType.NONE, enable_data_crcs=True)
        w.start(profile="ros2", library=LIBRARY)
        schema_ids: dict[int, int] = {}
        channel_ids: dict[int, int] = {}

        def copy_channel(ch) -> None:
            sc = res.schemas.get(ch.schema_id)
            if sc is not None and sc.id not in schema_ids:
                schema_ids[sc.id] = w.register_schema(sc.name, sc.encoding, sc.data)
            channel_ids[ch.id] = w.register_channel(
                ch.topic, ch.message_encoding, schema_ids.get(ch.schema_id, 0), dict(ch.metadata)
            )
            topics[ch.id] = TopicInfo(
                ch.topic,
                sc.name if sc is not None else "",
                _offered_qos(ch.metadata.get("offered_qos_profiles", "")),
                ch.metadata.get("topic_type_hash", ""),
            )

        for ch, msg in scan(src, res):
            if ch.id not in channel_ids:
                copy_channel(ch)
            w.add_message(
                channel_ids[ch.id], msg.log_time, msg.data, msg.publish_time, msg.sequence
            )
            topics[ch.id].count += 1
            start = msg.log_time if start is None else min(start, msg.log_time)
            end = max(end, msg.log_time)
        if not res.is_mcap:
            raise RepairRefused(f"{src}: {res.problem}; nothing written", exit_codes.BAD_INPUT)
        # Channels that were announced but got no message are kept too (the topic existed).
        for ch in res.channels.values():
            if ch.id not in channel_ids:
                copy_channel(ch)
        for name, data in res.metadata.items():
            w.add_metadata(name, data)
        for name, data in res.attachments.items():
            t = res.attachment_times.get(name, start or 0)
            w.add_attachment(t, t, name, res.attachment_types.get(name, ""), data)
        w.finish()
        f.flush()
        os.fsync(f.fileno())
    report = RepairReport(
        src,
        out,
        out / file_name,
        res.message_count,
        kept=res.kept_by_topic(),
        lost=res.lost_by_topic(),
        problems=list(res.problems),
        notes=list(res.notes),
        first_ns=res.first_ns,
        damaged=any(d.start != 0 or d.end != 8 for d in res.damage)  # not just the magic
        or bool(res.orphans)
        or res.data_crc_ok is False,  # bytes outside the chunks (metadata) are damaged
    )
    custom: dict[str, str] = {}
    if bag_dir is not None:
        _compare_with_metadata(bag_dir, res, report, custom)
    _verify(tmp / file_name, report.messages)
    custom["repaired_from"] = str(src.name)
    custom["repair"] = f"kept {report.messages} messages; lost {report.lost_messages}" + (
        f" ({'; '.join(report.problems)})" if report.problems else ""
    )
    write_metadata(tmp, bag_metadata(file_name, list(topics.values()), start or 0, end, custom))
    return report


def _compare_with_metadata(
    bag_dir: Path, res: ScanResult, report: RepairReport, custom: dict[str, str]
) -> None:
    """What the recorder's ``metadata.yaml`` claims beyond what the file held is lost too."""
    try:
        info = read_metadata(bag_dir)
    except ValueError as exc:
        report.notes.append(f"the original metadata.yaml is unreadable: {exc}")
        return
    if info is None:
        return
    for k, v in (info.get("custom_data") or {}).items():
        if isinstance(k, str) and isinstance(v, str):
            custom[k] = v
    claimed = claimed_counts(info)
    held = {t: s.count for t, s in report.kept.items()}
    lost_known = {t: s.count for t, s in report.lost.items()}
    for topic, c in claimed.items():
        missing = c - held.get(topic, 0) - lost_known.get(topic, 0)
        if missing > 0:
            report.lost.setdefault(topic, Span()).count += missing
    report.problems.extend(count_problems(claimed, held))


def _offered_qos(text: str) -> list:
    from walker_ros.core.sim.scenario import bounded_yaml

    try:
        qos = bounded_yaml(text) if text else []
    except ValueError:
        return []
    return qos if isinstance(qos, list) else []


def _verify(path: Path, expected: int) -> None:
    """Read the new file back with this scanner and with mcap's CRC-validating reader."""
    from mcap.reader import make_reader

    check = ScanResult()
    n = sum(1 for _ in scan(path, check))
    with path.open("rb") as f:
        reader = make_reader(f, validate_crcs=True)
        m = sum(1 for _ in reader.iter_messages())
    if n != expected or m != expected or not check.complete:
        raise RuntimeError(
            f"the recovered file reads back as {n} (scanner) / {m} (mcap) messages, not "
            f"{expected} ({check.problem or 'complete'}); nothing written"
        )
