"""Rebuilding a bag whose recorder was killed: a complete MCAP file and ``metadata.yaml``.

Every message that reached the disk (everything up to the recorder's last flush) is copied, with
its schema, channel (and offered QoS), times and sequence number, into a new MCAP file with a
summary and index; the metadata records and attachments are kept. The new file replaces the old
one only after it has been checked to hold the same number of messages.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import yaml
from mcap.writer import CompressionType, Writer

from walker_ros.bag.metadata import TopicInfo, bag_metadata, write_metadata
from walker_ros.bag.reader import ScanResult, mcap_file, scan


@dataclass(frozen=True)
class RepairReport:
    mcap: Path
    messages: int
    topics: int
    was_complete: bool
    problem: str


def repair(bag_dir: Path) -> RepairReport:
    bag_dir = Path(bag_dir)
    src = mcap_file(bag_dir)
    tmp = src.with_name(src.name + ".repairing")
    res = ScanResult()
    topics: dict[int, TopicInfo] = {}
    start, end = None, 0
    with tmp.open("wb") as f:
        w = Writer(f, compression=CompressionType.NONE)
        w.start(profile="ros2", library="walker_ros bag repair")
        schema_ids: dict[int, int] = {}
        channel_ids: dict[int, int] = {}

        def copy_channel(ch) -> None:
            sc = res.schemas[ch.schema_id]
            if sc.id not in schema_ids:
                schema_ids[sc.id] = w.register_schema(sc.name, sc.encoding, sc.data)
            channel_ids[ch.id] = w.register_channel(
                ch.topic, ch.message_encoding, schema_ids[sc.id], dict(ch.metadata)
            )
            qos = yaml.safe_load(ch.metadata.get("offered_qos_profiles", "[]")) or []
            topics[ch.id] = TopicInfo(
                ch.topic, sc.name, qos, ch.metadata.get("topic_type_hash", "")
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
        # Channels that were announced but got no message are kept too (the topic existed).
        for ch in res.channels.values():
            if ch.id not in channel_ids and ch.schema_id in res.schemas:
                copy_channel(ch)
        for name, data in res.metadata.items():
            w.add_metadata(name, data)
        for name, data in res.attachments.items():
            media = res.attachment_types.get(name, "application/octet-stream")
            w.add_attachment(start or 0, start or 0, name, media, data)
        w.finish()
        f.flush()
        os.fsync(f.fileno())
    check = ScanResult()
    n = sum(1 for _ in scan(tmp, check))
    if n != res.message_count or not check.complete:
        tmp.unlink()
        raise RuntimeError(
            f"repaired file holds {n} of {res.message_count} messages; kept the original"
        )
    os.replace(tmp, src)
    write_metadata(bag_dir, bag_metadata(src.name, list(topics.values()), start or 0, end))
    return RepairReport(src, res.message_count, len(topics), res.complete, res.problem)
