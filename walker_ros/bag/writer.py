"""The bag writer: one rosbag2 directory with one MCAP file, written so that a kill loses little.

MCAP profile ``ros2``, ``ros2msg`` schemas with every nested definition (``schema.py``), ``cdr``
channels with the publishers' offered QoS in the channel metadata (as rosbag2 does), and the
serialized bytes exactly as received. Messages go into uncompressed chunks; ``flush()`` closes the
open chunk and fsyncs the file, so after a kill -9 everything up to the last flush is on disk and
``walker_bag repair`` can rebuild the summary and ``metadata.yaml``. ``close()`` writes the MCAP
summary and ``metadata.yaml``.
"""

from __future__ import annotations

import os
from pathlib import Path

import yaml
from mcap.writer import CompressionType, Writer

from walker_ros.bag.metadata import TopicInfo, bag_metadata, write_metadata
from walker_ros.bag.schema import message_definition

LIBRARY = "walker_ros bag writer"


class _ChunkFlushingWriter(Writer):
    """mcap's Writer with a public way to close the current chunk (name-mangled in mcap 1.6,
    which requirements.txt pins; a test checks that flushed messages are on disk)."""

    def close_chunk(self) -> None:
        self._Writer__finalize_chunk()  # type: ignore[attr-defined]


class BagWriter:
    def __init__(self, bag_dir: Path, chunk_size: int = 4 * 1024 * 1024) -> None:
        bag_dir = Path(bag_dir)
        if bag_dir.exists() and any(bag_dir.iterdir()):
            raise FileExistsError(f"bag directory {bag_dir} exists and is not empty")
        bag_dir.mkdir(parents=True, exist_ok=True)
        self.dir = bag_dir
        self.file_name = f"{bag_dir.name}_0.mcap"
        self._f = (bag_dir / self.file_name).open("wb")
        self._w = _ChunkFlushingWriter(
            self._f, chunk_size=chunk_size, compression=CompressionType.NONE
        )
        self._w.start(profile="ros2", library=LIBRARY)
        self._schemas: dict[str, int] = {}
        self.topics: dict[str, TopicInfo] = {}
        self._channels: dict[str, int] = {}
        self.start_ns: int | None = None
        self.end_ns = 0
        self.custom: dict[str, str] = {}
        self.closed = False

    def add_topic(self, name: str, type_name: str, offered_qos: list[dict], type_hash: str = ""):
        if name in self.topics:
            return
        if type_name not in self._schemas:
            text = message_definition(type_name)
            self._schemas[type_name] = self._w.register_schema(
                name=type_name, encoding="ros2msg", data=text.encode()
            )
        self._channels[name] = self._w.register_channel(
            topic=name,
            message_encoding="cdr",
            schema_id=self._schemas[type_name],
            metadata={
                "offered_qos_profiles": yaml.safe_dump(offered_qos, sort_keys=False),
                "topic_type_hash": type_hash,
            },
        )
        self.topics[name] = TopicInfo(name, type_name, offered_qos, type_hash)

    def write(self, topic: str, log_time_ns: int, data: bytes) -> None:
        info = self.topics[topic]
        self._w.add_message(
            channel_id=self._channels[topic],
            log_time=log_time_ns,
            data=data,
            publish_time=log_time_ns,
            sequence=info.count,
        )
        info.count += 1
        if self.start_ns is None or log_time_ns < self.start_ns:
            self.start_ns = log_time_ns
        self.end_ns = max(self.end_ns, log_time_ns)

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        self._w.add_metadata(name, {k: str(v) for k, v in data.items()})

    def add_attachment(self, name: str, media_type: str, data: bytes, time_ns: int) -> None:
        self._w.add_attachment(time_ns, time_ns, name, media_type, data)

    @property
    def message_count(self) -> int:
        return sum(t.count for t in self.topics.values())

    def flush(self) -> None:
        """Close the open chunk and put everything written so far on disk."""
        if self.closed:
            return
        self._w.close_chunk()
        self._f.flush()
        os.fsync(self._f.fileno())

    def metadata(self) -> dict:
        return bag_metadata(
            self.file_name,
            list(self.topics.values()),
            self.start_ns or 0,
            self.end_ns,
            self.custom,
        )

    def close(self) -> Path:
        if not self.closed:
            self._w.finish()
            self._f.flush()
            os.fsync(self._f.fileno())
            self._f.close()
            self.closed = True
        return write_metadata(self.dir, self.metadata())
