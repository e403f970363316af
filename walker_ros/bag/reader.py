"""Reading a bag's MCAP file front to back, tolerant of a file cut short.

The recorder's file is a sequence of records; a kill leaves it without its summary, and a cut
(a full disk, a truncated copy) can end it in the middle of a record. ``scan`` streams the records
and stops cleanly at the first one that is incomplete, saying so: everything before it is used.
Messages are returned as raw CDR bytes; ``decoder`` turns them into objects with the schemas
embedded in the file (``mcap_ros2``), so no message package needs to be installed.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from mcap.records import Attachment, Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader


@dataclass
class ScanResult:
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    attachments: dict[str, bytes] = field(default_factory=dict)
    attachment_types: dict[str, str] = field(default_factory=dict)  # name -> media type
    message_count: int = 0
    complete: bool = True  # False: the file ended before its footer
    problem: str = ""


def mcap_file(path: Path) -> Path:
    """The MCAP file of a bag directory (or the file itself)."""
    path = Path(path)
    if path.is_file():
        return path
    files = sorted(path.glob("*.mcap"))
    if not files:
        raise FileNotFoundError(f"no .mcap file in {path}")
    if len(files) > 1:
        raise ValueError(f"{path} holds {len(files)} .mcap files; give one of them")
    return files[0]


def scan(path: Path, result: ScanResult | None = None) -> Iterator[tuple[Channel, Message]]:
    """Yield (channel, message) in file order; fill ``result`` with everything else seen."""
    res = result if result is not None else ScanResult()
    with mcap_file(path).open("rb") as f:
        reader = StreamReader(f, skip_magic=False)
        records = reader.records
        saw_footer = False
        while True:
            try:
                rec = next(records)
            except StopIteration:
                break
            except Exception as exc:  # an incomplete record at the end of a cut file
                res.complete = False
                res.problem = f"{type(exc).__name__}: {exc}"
                break
            if isinstance(rec, Schema):
                res.schemas[rec.id] = rec
            elif isinstance(rec, Channel):
                res.channels[rec.id] = rec
            elif isinstance(rec, Message):
                res.message_count += 1
                yield res.channels[rec.channel_id], rec
            elif isinstance(rec, Metadata):
                res.metadata[rec.name] = dict(rec.metadata)
            elif isinstance(rec, Attachment):
                res.attachments[rec.name] = bytes(rec.data)
                res.attachment_types[rec.name] = rec.media_type
            elif type(rec).__name__ == "Footer":
                saw_footer = True
        if not saw_footer and res.complete:
            res.complete = False
            res.problem = "the file ends without its summary (the recorder did not close it)"


class Decoders:
    """Decode CDR bytes with the file's own ros2msg schemas (one decoder per schema)."""

    def __init__(self, result: ScanResult) -> None:
        from mcap_ros2.decoder import DecoderFactory

        self._factory = DecoderFactory()
        self._result = result
        self._cache: dict[int, object] = {}

    def decode(self, channel: Channel, data: bytes):
        fn = self._cache.get(channel.schema_id)
        if fn is None:
            schema = self._result.schemas[channel.schema_id]
            fn = self._factory.decoder_for(channel.message_encoding, schema)
            if fn is None:
                raise ValueError(f"cannot decode {channel.topic} ({schema.name})")
            self._cache[channel.schema_id] = fn
        return fn(data)  # type: ignore[operator]
