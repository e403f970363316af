"""rosbag2 ``metadata.yaml`` (format version 9, storage ``mcap``), written with the bag's counts."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import yaml

ROSBAG2_VERSION = 9
INFINITE = {"sec": 9223372036, "nsec": 854775807}


def qos_dict(reliability: str, durability: str, depth: int, history: str = "keep_last") -> dict:
    """One offered QoS profile as rosbag2 stores it."""
    return {
        "history": history,
        "depth": depth,
        "reliability": reliability,
        "durability": durability,
        "deadline": dict(INFINITE),
        "lifespan": dict(INFINITE),
        "liveliness": "automatic",
        "liveliness_lease_duration": dict(INFINITE),
        "avoid_ros_namespace_conventions": False,
    }


@dataclass
class TopicInfo:
    name: str
    type: str  # pkg/msg/Type
    offered_qos: list[dict] = field(default_factory=list)
    type_hash: str = ""
    count: int = 0


def bag_metadata(
    file_name: str, topics: list[TopicInfo], start_ns: int, end_ns: int, custom: dict | None = None
) -> dict:
    total = sum(t.count for t in topics)
    if total == 0:
        start_ns = end_ns = 0
    duration = max(0, end_ns - start_ns)
    return {
        "rosbag2_bagfile_information": {
            "version": ROSBAG2_VERSION,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start_ns},
            "message_count": total,
            "topics_with_message_count": [
                {
                    "topic_metadata": {
                        "name": t.name,
                        "type": t.type,
                        "serialization_format": "cdr",
                        "offered_qos_profiles": t.offered_qos,
                        "type_description_hash": t.type_hash,
                    },
                    "message_count": t.count,
                }
                for t in topics
            ],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [file_name],
            "files": [
                {
                    "path": file_name,
                    "starting_time": {"nanoseconds_since_epoch": start_ns},
                    "duration": {"nanoseconds": duration},
                    "message_count": total,
                }
            ],
            "custom_data": dict(custom or {}),
            "ros_distro": "kilted",
        }
    }


def write_metadata(bag_dir: Path, data: dict) -> Path:
    """Write ``metadata.yaml`` atomically (a crash never leaves half a file)."""
    path = bag_dir / "metadata.yaml"
    tmp = bag_dir / ".metadata.yaml.tmp"
    tmp.write_text(yaml.safe_dump(data, sort_keys=False))
    os.replace(tmp, path)
    return path
