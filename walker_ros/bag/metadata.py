"""rosbag2 ``metadata.yaml`` (format version 9, storage ``mcap``), written with the bag's counts,
and read back to check those counts against the file (``count_problems``)."""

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


class _NoAliasDumper(yaml.SafeDumper):
    """Writes shared values out in full (no ``&id001`` anchors, which strict readers refuse)."""

    def ignore_aliases(self, data) -> bool:
        return True


def dump_yaml(data) -> str:
    return yaml.dump(data, Dumper=_NoAliasDumper, sort_keys=False)


def write_metadata(bag_dir: Path, data: dict) -> Path:
    """Write ``metadata.yaml`` atomically (a crash never leaves half a file)."""
    path = bag_dir / "metadata.yaml"
    tmp = bag_dir / ".metadata.yaml.tmp"
    tmp.write_text(dump_yaml(data))
    os.replace(tmp, path)
    return path


MAX_METADATA_BYTES = 16 * 1024 * 1024


def read_metadata(bag_dir: Path) -> dict | None:
    """The ``rosbag2_bagfile_information`` of ``bag_dir/metadata.yaml``; None if there is none;
    ``ValueError`` (one line) if it is unusable: not a regular file (a FIFO is not waited on),
    too large, not UTF-8 YAML (NUL bytes, binary), aliases beyond the bound, a key given twice,
    or the wrong shape (no mapping of a list of topics, ``custom_data`` not a mapping)."""
    from walker_ros.core.sim.input_files import read_regular_file
    from walker_ros.core.sim.scenario import bounded_yaml

    path = Path(bag_dir) / "metadata.yaml"
    if not path.exists() and not path.is_symlink():
        return None
    raw = read_regular_file(
        path, MAX_METADATA_BYTES, "metadata file"
    )  # InputFileError: a ValueError
    try:
        data = bounded_yaml(raw.decode("utf-8"))
        if not isinstance(data, dict) or "rosbag2_bagfile_information" not in data:
            raise TypeError("no rosbag2_bagfile_information mapping")
        info = data["rosbag2_bagfile_information"]
        if not isinstance(info, dict) or not isinstance(
            info.get("topics_with_message_count"), list
        ):
            raise TypeError("no list of topics (topics_with_message_count)")
        if not isinstance(info.get("custom_data") or {}, dict):
            raise TypeError("custom_data is not a mapping")
    except UnicodeDecodeError as exc:
        raise ValueError(
            f"{path} is not a rosbag2 metadata file: not UTF-8 text (byte 0x"
            f"{raw[exc.start]:02x} at offset {exc.start})"
        ) from None
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{path} is not a rosbag2 metadata file: {exc}") from None
    return info


def claimed_counts(info: dict) -> dict[str, int]:
    """Messages per topic that ``metadata.yaml`` says the bag holds."""
    out: dict[str, int] = {}
    for t in info.get("topics_with_message_count") or []:
        try:
            name, count = t["topic_metadata"]["name"], t["message_count"]
        except (KeyError, TypeError):
            continue
        if isinstance(name, str) and isinstance(count, int):
            out[name] = count
    return out


def count_problems(claimed: dict[str, int], held: dict[str, int]) -> list[str]:
    """One line per topic whose count in ``metadata.yaml`` differs from the file's."""
    out = []
    for topic in sorted(set(claimed) | set(held)):
        c, h = claimed.get(topic, 0), held.get(topic, 0)
        if c != h:
            out.append(f"metadata.yaml says {c} messages on {topic}, the file holds {h}")
    return out
