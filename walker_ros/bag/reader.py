"""Reading a bag's MCAP file front to back, verifying every CRC and telling what is damaged.

``scan`` streams the messages of every chunk whose CRC checks (``records.Scanner``: damaged
regions are skipped, the scan resynchronises on the next valid record, a file cut short is read
up to its last whole record) and fills a ``ScanResult`` with everything else: schemas, channels,
metadata, attachments, and what was kept and what was lost, per topic, with log-time ranges.
Messages are raw CDR bytes; ``Decoders`` turns them into objects with the schemas embedded in the
file (``mcap_ros2``), so no message package needs to be installed.
"""

from __future__ import annotations

import mmap
import os
from collections.abc import Collection, Iterator
from dataclasses import dataclass, field
from pathlib import Path

from mcap.records import Attachment, Channel, Message, Metadata, Schema

from walker_ros.bag.records import Damage, Scanner, Span
from walker_ros.core.sim.input_files import regular_file_problem


class NotABag(ValueError):
    """The path holds no MCAP data at all (an empty or foreign file)."""


@dataclass
class ScanResult:
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    attachments: dict[str, bytes] = field(default_factory=dict)
    attachment_types: dict[str, str] = field(default_factory=dict)  # name -> media type
    attachment_times: dict[str, int] = field(default_factory=dict)  # name -> log time
    message_count: int = 0
    complete: bool = True  # the file is whole: footer read, every CRC checks, nothing skipped
    problem: str = ""  # one line: what is wrong (empty when complete)
    is_mcap: bool = True  # False: an empty file or no MCAP record in it
    size: int = 0
    kept: dict[int, Span] = field(default_factory=dict)  # by channel id: messages read
    damage: list[Damage] = field(default_factory=list)  # regions skipped, with what they held
    problems: list[str] = field(default_factory=list)  # every finding, one line each
    notes: list[str] = field(default_factory=list)  # accepted without a CRC to vouch for them
    cut_at: int | None = None  # the file ends in a record cut short at this offset
    writer_counts: dict[int, int] | None = None  # the writer's statistics (a complete file)
    orphans: dict[int, int] = field(default_factory=dict)  # messages of unknown channels
    chunks: int = 0
    data_crc_ok: bool | None = None  # the data-end CRC (None: the file has none)
    summary_ok: bool | None = None  # the summary's CRC (None: no summary)
    damaged: bool = False  # something was skipped or failed a CRC (a cut alone is not damage)

    def topic_of(self, channel_id: int) -> str:
        ch = self.channels.get(channel_id)
        return ch.topic if ch is not None else f"(channel {channel_id}, definition lost)"

    def kept_by_topic(self) -> dict[str, Span]:
        out: dict[str, Span] = {}
        for cid, span in self.kept.items():
            out.setdefault(self.topic_of(cid), Span()).merge(span)
        return out

    def lost_by_topic(self) -> dict[str, Span]:
        """Messages the file held that were not read, by topic: from the message indexes of the
        damaged chunks (with log times), and beyond those what the writer's statistics count."""
        by_cid: dict[int, Span] = {}
        for d in self.damage:
            for cid, span in d.lost.items():
                by_cid.setdefault(cid, Span()).merge(span)
        for cid, n in self.orphans.items():
            by_cid.setdefault(cid, Span()).count += n
        for cid, claimed in (self.writer_counts or {}).items():
            kept = self.kept.get(cid, Span()).count
            known = by_cid.get(cid, Span()).count
            if claimed > kept + known:
                by_cid.setdefault(cid, Span()).count += claimed - kept - known
        out: dict[str, Span] = {}
        for cid, span in by_cid.items():
            if span.count:
                out.setdefault(self.topic_of(cid), Span()).merge(span)
        return out

    @property
    def first_ns(self) -> int | None:
        times = [s.first_ns for s in self.kept.values() if s.first_ns is not None]
        return min(times) if times else None


def mcap_file(path: Path) -> Path:
    """The MCAP file of a bag directory (or the file itself); only a regular file."""
    path = Path(path)
    if path.is_file():
        return path
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file or directory")
    if not path.is_dir():  # a FIFO, a device: never opened (a FIFO would block for ever)
        raise ValueError(regular_file_problem(path, "bag file"))
    named = sorted(path.glob("*.mcap"))
    files = [p for p in named if p.is_file()]
    if not files and named:
        raise ValueError(regular_file_problem(named[0], "bag file"))
    if not files:
        raise FileNotFoundError(f"no .mcap file in {path}")
    if len(files) > 1:
        raise ValueError(f"{path} holds {len(files)} .mcap files; give one of them")
    return files[0]


def scan(
    path: Path, result: ScanResult | None = None, topics: Collection[str] | None = None
) -> Iterator[tuple[Channel, Message]]:
    """Yield (channel, message) of every verified chunk in file order; fill ``result`` with
    everything else seen (complete once the generator is exhausted). An empty or foreign file
    yields nothing and sets ``is_mcap`` False. With ``topics``, only their messages are yielded
    (the others counted in ``result`` all the same, without being copied out)."""
    res = result if result is not None else ScanResult()
    with mcap_file(path).open("rb") as f:
        res.size = os.fstat(f.fileno()).st_size
        buf = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) if res.size else b""
        sc = Scanner(buf)
        sc.on_schema = lambda s: res.schemas.__setitem__(s.id, s)

        def on_channel(c: Channel) -> None:
            res.channels[c.id] = c
            if topics is not None and c.topic not in topics:
                sc.skip.add(c.id)

        sc.on_channel = on_channel
        sc.on_metadata = lambda m: _add_metadata(res, m)
        sc.on_attachment = lambda a: _add_attachment(res, a)
        counts: dict[int, int] = {}
        first: dict[int, int] = {}
        last: dict[int, int] = {}
        channels = res.channels

        def on_skipped(cid: int, t: int) -> None:
            if cid in counts:
                counts[cid] += 1
                if t < first[cid]:
                    first[cid] = t
                if t > last[cid]:
                    last[cid] = t
            else:
                counts[cid], first[cid], last[cid] = 1, t, t

        sc.on_skipped = on_skipped
        walk = sc.messages()
        try:
            for cid, msg in walk:
                ch = channels.get(cid)
                if ch is None:
                    ch = _fallback_channel(res, sc, cid)
                    if ch is None:
                        res.orphans[cid] = res.orphans.get(cid, 0) + 1
                        continue
                t = msg.log_time
                if cid in counts:
                    counts[cid] += 1
                    if t < first[cid]:
                        first[cid] = t
                    if t > last[cid]:
                        last[cid] = t
                else:
                    counts[cid], first[cid], last[cid] = 1, t, t
                yield ch, msg
        finally:
            for cid, n in counts.items():
                res.kept[cid] = Span(n, first[cid], last[cid])
            res.message_count = sum(counts.values())
            walk.close()  # a consumer that stopped early: release the views into the file
            _conclude(res, sc)
            if isinstance(buf, mmap.mmap):
                buf.close()


def _add_metadata(res: ScanResult, m: Metadata) -> None:
    res.metadata[m.name] = dict(m.metadata)


def _add_attachment(res: ScanResult, a: Attachment) -> None:
    res.attachments[a.name] = bytes(a.data)
    res.attachment_types[a.name] = a.media_type
    res.attachment_times[a.name] = a.log_time


def _fallback_channel(res: ScanResult, sc: Scanner, cid: int) -> Channel | None:
    """A channel whose own record was not read: the summary's copy, else one salvaged from a
    damaged chunk (noted as unverified); its schema likewise."""
    ch = sc.summary_channels.get(cid)
    source = "the summary"
    if ch is None:
        ch = sc.salvaged_channels.get(cid)
        source = "a damaged chunk (unverified)"
    if ch is None:
        return None
    res.channels[cid] = ch
    if ch.schema_id and ch.schema_id not in res.schemas:
        sch = sc.summary_schemas.get(ch.schema_id) or sc.salvaged_schemas.get(ch.schema_id)
        if sch is not None:
            res.schemas[sch.id] = sch
    res.notes.append(f"channel {cid} ({ch.topic}) defined from {source}")
    return ch


def _conclude(res: ScanResult, sc: Scanner) -> None:
    res.is_mcap = sc.is_mcap
    res.damage = sc.damage
    res.cut_at = sc.cut_at
    res.chunks = sc.chunks
    res.data_crc_ok, res.summary_ok = sc.data_crc_ok, sc.summary_ok
    res.damaged = bool(sc.damage or res.orphans) or False in (sc.data_crc_ok, sc.summary_ok)
    res.notes.extend(sc.notes)
    for cid, ch in sc.summary_channels.items():  # announced channels that got no message
        res.channels.setdefault(cid, ch)
    for sid, sch in sc.summary_schemas.items():
        res.schemas.setdefault(sid, sch)
    if sc.stats is not None:
        res.writer_counts = dict(sc.stats.channel_message_counts)
    problems = res.problems
    if not sc.is_mcap:
        problems.append(
            "the file is empty"
            if res.size == 0
            else f"not an MCAP file ({res.size} bytes, no MCAP magic and no valid record)"
        )
    for d in sc.damage:
        lost = d.lost_messages
        held = f": {lost} messages lost" if lost else ""
        span = f"bytes {d.start}-{d.end} ({d.end - d.start} bytes)"
        problems.append(f"{span} skipped: {d.what}{held}")
    for cid, n in sorted(res.orphans.items()):
        problems.append(f"{n} messages of channel {cid} skipped: its definition was lost")
    if sc.data_crc_ok is False and not sc.damage:
        problems.append(
            "data section CRC mismatch: bytes outside the chunks are damaged (every chunk's own "
            "CRC checks, so the messages are intact; metadata records have no CRC of their own)"
        )
    if sc.summary_ok is False:
        problems.append("summary section CRC mismatch or damaged (the index is rebuilt by repair)")
    if sc.is_mcap and sc.cut_at is not None:
        problems.append(
            f"the file ends in a record cut short at byte {sc.cut_at} of {res.size} "
            "(the recorder did not close it)"
        )
    elif sc.is_mcap and not sc.footer:
        problems.append("the file ends without its summary (the recorder did not close it)")
    if sc.chunks_unverified:
        res.notes.append(f"{sc.chunks_unverified} chunks have no CRC (unverified)")
    res.complete = sc.is_mcap and not problems
    res.problem = "; ".join(problems)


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
