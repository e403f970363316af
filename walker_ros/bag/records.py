"""MCAP records read by hand, trusting nothing but the CRCs: the record scanner under every reader
of a walker bag (``reader.scan``: ``walker_bag info``, ``walker_analyze``, ``walker_replay``, and
``walker_bag repair``).

An MCAP file (https://mcap.dev/spec) is the magic ``\\x89MCAP0\\r\\n``, then records - an opcode
byte, a little-endian uint64 length and that many bytes - and the magic again. The data section
holds the header, then chunks (the recorder's messages with their schemas and channels, and a
CRC32 of the uncompressed records), each followed by its message-index records, and metadata and
attachment records (an attachment carries its own CRC32); it ends with a data-end record (the CRC32
of everything before it, when the writer computed it). The summary section repeats the schemas and
channels and holds statistics and indexes; the footer holds the summary's CRC32.

``Scanner`` walks the file front to back:

- a chunk is used only if its CRC checks (a chunk without a CRC is used and reported unverified);
- a chunk whose CRC fails is skipped whole: what it held is reported from the message-index records
  after it (messages per channel and their log times) and the writer's statistics;
- after bytes that are not a valid record (a damaged length, opcode or header) it resynchronises on
  the next offset where a valid record starts: the opcode is known, the length fits in the file,
  the record parses, and the records after it lead to a chunk or attachment whose CRC checks (or to
  the end of the file) - so it never lands inside a damaged chunk's messages;
- a file that ends in the middle of a record (a killed recorder, a full disk, a truncated copy) is
  read up to the last whole record;
- the data-end CRC, when present, is checked against the data section, and the summary's CRC
  against the summary, so damage outside the chunks is found too (metadata records, which have no
  CRC of their own, are then reported unverified).
"""

from __future__ import annotations

import re
import struct
import zlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

from mcap.records import Attachment, Channel, Message, Metadata, Schema

MAGIC = b"\x89MCAP0\r\n"
HEADER, FOOTER, SCHEMA, CHANNEL, MESSAGE, CHUNK, MESSAGE_INDEX, CHUNK_INDEX = range(1, 9)
ATTACHMENT, ATTACHMENT_INDEX, STATISTICS, METADATA, METADATA_INDEX, SUMMARY_OFFSET = range(9, 15)
DATA_END = 15
NAMES = {
    HEADER: "header",
    FOOTER: "footer",
    SCHEMA: "schema",
    CHANNEL: "channel",
    MESSAGE: "message",
    CHUNK: "chunk",
    MESSAGE_INDEX: "message index",
    CHUNK_INDEX: "chunk index",
    ATTACHMENT: "attachment",
    ATTACHMENT_INDEX: "attachment index",
    STATISTICS: "statistics",
    METADATA: "metadata",
    METADATA_INDEX: "metadata index",
    SUMMARY_OFFSET: "summary offset",
    DATA_END: "data end",
}
SUMMARY_OPS = {SCHEMA, CHANNEL, STATISTICS, CHUNK_INDEX, ATTACHMENT_INDEX}
SUMMARY_OPS |= {METADATA_INDEX, SUMMARY_OFFSET}
#: A candidate record start after damage: a known opcode and a length below 2^40.
_CANDIDATE = re.compile(rb"[\x01-\x0f](?=[\x00-\xff]{5}\x00\x00\x00)", re.DOTALL)
_FRAME = struct.Struct("<BQ")
_MSG = struct.Struct("<HIQQ")
_CHUNK_HEAD = struct.Struct("<QQQII")
_CHAIN_LIMIT = 64  # records walked from a resynchronisation candidate before it is trusted


class Bad(ValueError):
    """Bytes that are not a valid record; the message says what is wrong."""


@dataclass
class Span:
    """How many messages of one channel, and their first and last log time (ns)."""

    count: int = 0
    first_ns: int | None = None
    last_ns: int | None = None

    def add(self, t: int, n: int = 1) -> None:
        self.count += n
        self.first_ns = t if self.first_ns is None else min(self.first_ns, t)
        self.last_ns = t if self.last_ns is None else max(self.last_ns, t)

    def merge(self, other: Span) -> None:
        if other.count:
            self.count += other.count
            for t in (other.first_ns, other.last_ns):
                if t is not None:
                    self.first_ns = t if self.first_ns is None else min(self.first_ns, t)
                    self.last_ns = t if self.last_ns is None else max(self.last_ns, t)


@dataclass
class Damage:
    """Bytes ``[start, end)`` of the file that were skipped, why, and what they held (by channel id:
    from the message index of a damaged chunk; empty when nothing says)."""

    start: int
    end: int
    what: str
    lost: dict[int, Span] = field(default_factory=dict)
    chunk_times: tuple[int, int] | None = None  # a damaged chunk's header: first/last log time

    @property
    def lost_messages(self) -> int:
        return sum(s.count for s in self.lost.values())


@dataclass
class ChunkHead:
    start_ns: int
    end_ns: int
    uncompressed_size: int
    crc: int
    compression: str
    records_start: int  # offset of the records in the file
    records_len: int


@dataclass
class Stats:
    message_count: int
    channel_message_counts: dict[int, int]
    start_ns: int
    end_ns: int


class _Cur:
    """A bounded cursor over ``buf[pos:end]``; every read past ``end`` raises ``Bad``."""

    __slots__ = ("buf", "end", "pos")

    def __init__(self, buf, pos: int, end: int) -> None:
        self.buf, self.pos, self.end = buf, pos, end

    def take(self, n: int) -> int:
        p = self.pos
        if n < 0 or p + n > self.end:
            raise Bad(f"a field of {n} bytes runs past the end of its record")
        self.pos = p + n
        return p

    def u8(self) -> int:
        return self.buf[self.take(1)]

    def u16(self) -> int:
        return struct.unpack_from("<H", self.buf, self.take(2))[0]

    def u32(self) -> int:
        return struct.unpack_from("<I", self.buf, self.take(4))[0]

    def u64(self) -> int:
        return struct.unpack_from("<Q", self.buf, self.take(8))[0]

    def raw(self, n: int) -> bytes:
        p = self.take(n)
        return bytes(self.buf[p : p + n])

    def text(self) -> str:
        data = self.raw(self.u32())
        try:
            return data.decode("utf-8")
        except UnicodeDecodeError:
            raise Bad("a string that is not UTF-8") from None

    def str_map(self) -> dict[str, str]:
        n = self.u32()
        stop = self.take(n) + n
        sub = _Cur(self.buf, stop - n, stop)
        out = {}
        while sub.pos < stop:
            k = sub.text()
            out[k] = sub.text()
        return out

    def done(self) -> None:
        if self.pos != self.end:
            raise Bad(f"{self.end - self.pos} bytes left over at the end of the record")


def parse_schema(c: _Cur) -> Schema:
    sid = c.u16()
    name, encoding = c.text(), c.text()
    data = c.raw(c.u32())
    c.done()
    if sid == 0:
        raise Bad("schema id 0")
    return Schema(id=sid, name=name, encoding=encoding, data=data)


def parse_channel(c: _Cur) -> Channel:
    cid, sid = c.u16(), c.u16()
    topic, encoding = c.text(), c.text()
    meta = c.str_map()
    c.done()
    return Channel(id=cid, topic=topic, message_encoding=encoding, metadata=meta, schema_id=sid)


def parse_metadata(c: _Cur) -> Metadata:
    name = c.text()
    meta = c.str_map()
    c.done()
    return Metadata(name=name, metadata=meta)


def parse_attachment(c: _Cur) -> tuple[Attachment, bool | None]:
    """The attachment and whether its CRC checks (None: it has none)."""
    start = c.pos
    log_time, create_time = c.u64(), c.u64()
    name, media = c.text(), c.text()
    data = c.raw(c.u64())
    crc_at = c.pos
    crc = c.u32()
    c.done()
    ok = None if crc == 0 else zlib.crc32(memoryview(c.buf)[start:crc_at]) == crc
    att = Attachment(
        create_time=create_time, log_time=log_time, name=name, media_type=media, data=data
    )
    return att, ok


def parse_message_index(c: _Cur) -> tuple[int, list[tuple[int, int]]]:
    cid = c.u16()
    n = c.u32()
    if n % 16:
        raise Bad("a message index whose entries are not 16 bytes each")
    p = c.take(n)
    c.done()
    entries = list(struct.iter_unpack("<QQ", c.buf[p : p + n]))
    return cid, entries


def parse_chunk_head(c: _Cur) -> ChunkHead:
    start_ns, end_ns, usize, crc, clen = _CHUNK_HEAD.unpack_from(c.buf, c.take(_CHUNK_HEAD.size))
    if clen > 16:
        raise Bad("a chunk compression name longer than 16 bytes")
    compression = bytes(c.buf[c.take(clen) : c.pos]).decode("ascii", "replace")
    n = c.u64()
    p = c.take(n)
    c.done()
    if compression not in ("", "zstd", "lz4"):
        raise Bad(f"unknown chunk compression {compression!r}")
    if compression == "" and usize != n:
        raise Bad("an uncompressed chunk whose size fields disagree")
    if start_ns > end_ns:
        raise Bad("a chunk whose first message time is after its last")
    return ChunkHead(start_ns, end_ns, usize, crc, compression, p, n)


def parse_statistics(c: _Cur) -> Stats:
    count = c.u64()
    c.take(2 + 4 * 4)  # schema, channel, attachment, metadata and chunk counts
    start_ns, end_ns = c.u64(), c.u64()
    n = c.u32()
    if n % 10:
        raise Bad("statistics whose channel counts are not 10 bytes each")
    p = c.take(n)
    c.done()
    counts = dict(struct.iter_unpack("<HQ", c.buf[p : p + n]))
    return Stats(count, counts, start_ns, end_ns)


#: The fixed-size fields (bytes) and then the strings/byte arrays of the records the scanner only
#: checks: "s" a uint32-prefixed string, "b" a uint32-prefixed byte array.
_LAYOUT = {
    HEADER: (0, "ss"),
    FOOTER: (20, ""),
    CHUNK_INDEX: (32, "b"),  # then message_index_length, compression, sizes: see below
    ATTACHMENT_INDEX: (40, "ss"),
    METADATA_INDEX: (16, "s"),
    SUMMARY_OFFSET: (17, ""),
    DATA_END: (4, ""),
}


def parse_generic(op: int, c: _Cur) -> None:
    """Check that a record of a kind the scanner does not use parses (for resynchronising)."""
    if op == MESSAGE:
        c.take(_MSG.size)
        c.pos = c.end
    else:
        fixed, rest = _LAYOUT[op]
        c.take(fixed)
        for kind in rest:
            c.raw(c.u32()) if kind == "b" else c.text()
        if op == CHUNK_INDEX:
            c.take(8)
            c.text()
            c.take(16)
    c.done()


def decompress(head: ChunkHead, data) -> bytes | memoryview:
    if head.compression == "":
        return data
    if head.compression == "zstd":
        import zstandard

        return zstandard.ZstdDecompressor().decompress(
            bytes(data), max_output_size=head.uncompressed_size
        )
    import lz4.frame  # type: ignore[import-not-found]

    return lz4.frame.decompress(bytes(data))


class Scanner:
    """One pass over an MCAP file's bytes (see the module docstring). ``on_*`` callbacks receive
    what is found; ``messages()`` yields (channel id, Message) of every verified chunk in file
    order. Everything skipped is in ``damage``; ``cut_at`` is where a file cut short ends."""

    def __init__(self, buf) -> None:
        self.buf = buf
        self.n = len(buf)
        self.damage: list[Damage] = []
        self.notes: list[str] = []  # things accepted without a CRC to vouch for them
        self.cut_at: int | None = None  # the file ends in a record cut short here
        self.cut_times: tuple[int, int] | None = None  # ... and its chunk's log times, if one
        self.is_mcap = True
        self.footer = False
        self.data_end_at: int | None = None
        self.data_crc_ok: bool | None = None
        self.summary_ok: bool | None = None
        self.stats: Stats | None = None
        self.chunks = 0
        self.chunks_unverified = 0
        self.chunked = False
        self.summary_schemas: dict[int, Schema] = {}
        self.summary_channels: dict[int, Channel] = {}
        self.salvaged_schemas: dict[int, Schema] = {}  # from damaged chunks (unverified)
        self.salvaged_channels: dict[int, Channel] = {}
        self.on_schema: Callable[[Schema], None] = lambda s: None
        self.on_channel: Callable[[Channel], None] = lambda c: None
        self.on_metadata: Callable[[Metadata], None] = lambda m: None
        self.on_attachment: Callable[[Attachment], None] = lambda a: None
        #: channel ids whose messages (in verified chunks) are only counted: ``on_skipped(cid,
        #: log time)`` instead of a Message built and yielded (a reader that needs few topics)
        self.skip: set[int] = set()
        self.on_skipped: Callable[[int, int], None] = lambda cid, t: None
        self._last_damaged_chunk: Damage | None = None

    # -- framing ------------------------------------------------------------------------------
    def frame(self, pos: int) -> tuple[int, int] | None:
        """(opcode, end) of a record at ``pos`` whose framing fits in the file, else None."""
        if self.n - pos < 9:
            return None
        op, length = _FRAME.unpack_from(self.buf, pos)
        end = pos + 9 + length
        if op not in NAMES or end > self.n:
            return None
        return op, end

    def _check_record(self, pos: int, op: int, end: int, chunked: bool) -> str:
        """'strong' (a chunk or attachment whose CRC checks), 'weak' (parses) or '' (bad)."""
        c = _Cur(self.buf, pos + 9, end)
        try:
            if op == CHUNK:
                head = parse_chunk_head(c)
                if head.crc == 0:
                    return "weak"
                data = decompress(head, memoryview(self.buf)[head.records_start : end])
                return "strong" if zlib.crc32(data) == head.crc else ""
            if op == ATTACHMENT:
                _, ok = parse_attachment(c)
                return "strong" if ok else ("weak" if ok is None else "")
            if op in (SCHEMA, CHANNEL, MESSAGE) and chunked:
                return ""  # in a chunked file these live inside chunks: not a top-level start
            if op == SCHEMA:
                parse_schema(c)
            elif op == CHANNEL:
                parse_channel(c)
            elif op == METADATA:
                parse_metadata(c)
            elif op == MESSAGE_INDEX:
                parse_message_index(c)
            elif op == STATISTICS:
                parse_statistics(c)
            else:
                parse_generic(op, c)
        except Exception:  # any failure means "not a record"
            return ""
        return "weak"

    def _chain_ok(self, q: int) -> bool:
        """Whether a record starts at ``q``: the records from there parse and lead to a strong
        record, the footer, or the exact end of the file. Messages outside chunks are followed
        until that is decided: in a chunked file they are the inside of a damaged chunk."""
        pos, walked = q, 0
        seen_msg, seen_chunk, in_summary = False, self.chunked, False
        while True:
            if pos == self.n:
                return True
            if self.buf[pos : pos + 8] == MAGIC and pos + 8 == self.n:
                return True
            fr = self.frame(pos)
            if fr is None:
                return False
            op, end = fr
            if op == HEADER and pos != 8:
                return False
            if op in (CHUNK, MESSAGE_INDEX):
                seen_chunk = True
            seen_msg = seen_msg or op == MESSAGE
            if seen_msg and seen_chunk:
                return False  # messages outside chunks in a chunked file: inside a bad chunk
            kind = self._check_record(pos, op, end, seen_chunk and not in_summary)
            if not kind:
                return False
            if kind == "strong" or op == FOOTER:
                return True
            in_summary = in_summary or op == DATA_END
            walked += 1
            if walked >= _CHAIN_LIMIT and not seen_msg:
                return True
            pos = end

    def resync(self, start: int) -> int | None:
        """The first offset >= ``start`` where a valid record starts (see ``_chain_ok``)."""
        for m in _CANDIDATE.finditer(self.buf, start):
            q = m.start()
            if self.frame(q) is not None and self._chain_ok(q):
                return q
            if self.buf[q : q + 8] == MAGIC and q + 8 == self.n:
                return q
        tail = self.buf.rfind(MAGIC, start)
        if tail >= 0 and tail + 8 == self.n:
            return tail
        return None

    def _damaged(self, start: int, end: int, what: str) -> Damage:
        d = Damage(start, end, what)
        if self.damage and self.damage[-1].end == start and not self.damage[-1].chunk_times:
            prev = self.damage[-1]  # one region, not many adjacent pieces
            prev.end = end
            return prev
        self.damage.append(d)
        return d

    # -- the summary (read first: it defines the channels of chunks that may be damaged) -------
    def read_summary(self) -> None:
        n = self.n
        if n < 8 + 9 + 20 + 8 or self.buf[n - 8 :] != MAGIC:
            return
        foot = n - 8 - 29
        if self.buf[foot] != FOOTER or _FRAME.unpack_from(self.buf, foot)[1] != 20:
            return
        s_start, _s_off, s_crc = struct.unpack_from("<QQI", self.buf, foot + 9)
        if s_start == 0:
            self.summary_ok = True
            return
        if not 8 < s_start <= foot:
            self.summary_ok = False
            return
        crc = zlib.crc32(memoryview(self.buf)[s_start : foot + 9 + 16])
        self.summary_ok = s_crc == 0 or crc == s_crc
        if not self.summary_ok:
            return
        pos = s_start
        while pos < foot:
            fr = self.frame(pos)
            if fr is None or fr[1] > foot:
                self.summary_ok = False
                return
            op, end = fr
            c = _Cur(self.buf, pos + 9, end)
            try:
                if op == SCHEMA:
                    sc = parse_schema(c)
                    self.summary_schemas[sc.id] = sc
                elif op == CHANNEL:
                    ch = parse_channel(c)
                    self.summary_channels[ch.id] = ch
                elif op == STATISTICS:
                    self.stats = parse_statistics(c)
            except Bad:
                self.summary_ok = False
                return
            pos = end

    def _detect_chunked(self) -> bool:
        """Whether messages live in chunks: the first chunk or message record after the header
        decides; if damage comes first, assume chunks (then no message outside a verified chunk
        is ever read - the safe side for a damaged file)."""
        pos = 8
        for _ in range(_CHAIN_LIMIT):
            fr = self.frame(pos)
            if fr is None:
                return True
            op, end = fr
            if op == CHUNK:
                return True
            if op in (MESSAGE, DATA_END):
                return False
            pos = end
        return True

    # -- the walk -----------------------------------------------------------------------------
    def messages(self) -> Iterator[tuple[int, Message]]:
        buf, n = self.buf, self.n
        if n == 0:
            self.is_mcap = False
            self.notes.append("the file is empty")
            return
        self.read_summary()
        self.chunked = self._detect_chunked()
        pos = 8
        if buf[:8] != MAGIC:
            q = self.resync(0)
            if q is None:
                self.is_mcap = False
                self.notes.append("no MCAP magic and no MCAP record anywhere: not an MCAP file")
                return
            self._damaged(0, q, "the leading magic bytes are damaged" if q == 8 else "bad bytes")
            pos = q
        while pos < n:
            if buf[pos : pos + 8] == MAGIC and pos + 8 == n:
                if not self.footer:
                    self.notes.append("the file ends with its magic but without a footer")
                return
            fr = self.frame(pos)
            if fr is None:
                pos = self._skip(pos, "not a valid record")
                continue
            op, end = fr
            c = _Cur(buf, pos + 9, end)
            try:
                if op == CHUNK:
                    ok = yield from self._chunk(pos, end, c)
                    if not ok:
                        pos = self._skip_chunk(pos, end)
                        continue
                elif op == MESSAGE_INDEX:
                    cid, entries = parse_message_index(c)
                    d = self._last_damaged_chunk
                    if d is not None:
                        span = d.lost.setdefault(cid, Span())
                        for t, _off in entries:
                            span.add(t)
                    pos = end
                    continue
                elif op == METADATA:
                    self.on_metadata(parse_metadata(c))
                elif op == ATTACHMENT:
                    att, ok = parse_attachment(c)
                    if ok is False:
                        self._damaged(pos, end, f"attachment {att.name!r}: CRC mismatch")
                    else:
                        if ok is None:
                            self.notes.append(f"attachment {att.name!r} has no CRC (unverified)")
                        self.on_attachment(att)
                elif op == SCHEMA:
                    self.on_schema(parse_schema(c))
                elif op == CHANNEL:
                    self.on_channel(parse_channel(c))
                elif op == MESSAGE:
                    if self.chunked:
                        raise Bad("a message outside the chunks of a chunked file")
                    yield self._message(c)
                elif op == DATA_END:
                    self._data_end(pos, c)
                elif op == FOOTER:
                    parse_generic(op, c)
                    self.footer = True
                elif op == HEADER:
                    if pos != 8:
                        raise Bad("a header record after the start of the file")
                    parse_generic(op, c)
                else:  # summary and index records: checked, not used
                    if op == STATISTICS:
                        parse_statistics(c)
                    else:
                        parse_generic(op, c)
            except Bad as exc:
                pos = self._skip(pos, f"bad {NAMES[op]} record ({exc})")
                continue
            if op != CHUNK:
                self._last_damaged_chunk = None
            pos = end

    def _skip(self, pos: int, why: str) -> int:
        q = self.resync(pos + 1)
        if q is None:
            self.cut_at = pos
            if self.buf[pos] == CHUNK and self.n - pos >= 9 + 16:
                self.cut_times = struct.unpack_from("<QQ", self.buf, pos + 9)
            return self.n
        # Message indexes right after the skipped bytes index a chunk inside them (a chunk read
        # whole resets this): they say what was lost.
        self._last_damaged_chunk = self._damaged(pos, q, why)
        return q

    def _skip_chunk(self, pos: int, end: int) -> int:
        """A chunk that fails its CRC: skip it whole if a record follows it, else resync."""
        d = self.damage[-1]
        if end == self.n or self._chain_ok(end):
            self._last_damaged_chunk = d
            return end
        self.damage.pop()
        return self._skip(pos, "a chunk whose framing is damaged")

    def _chunk(self, pos: int, end: int, c: _Cur):
        """Yield the messages of a chunk whose CRC checks; False if it is damaged."""
        self._last_damaged_chunk = None
        head = parse_chunk_head(c)  # Bad: the header itself is damaged (resync)
        try:
            data = decompress(head, memoryview(self.buf)[head.records_start : end])
        except Exception as exc:  # a damaged compressed chunk
            self.damage.append(Damage(pos, end, f"chunk cannot be decompressed ({exc})"))
            self.damage[-1].chunk_times = (head.start_ns, head.end_ns)
            self._salvage(b"")
            return False
        if head.crc != 0 and zlib.crc32(data) != head.crc:
            self.damage.append(Damage(pos, end, "chunk CRC mismatch"))
            self.damage[-1].chunk_times = (head.start_ns, head.end_ns)
            self._salvage(data)
            return False
        if head.crc == 0:
            self.chunks_unverified += 1
        self.chunks += 1
        self.chunked = True
        mv = memoryview(data)
        p, stop = 0, len(mv)
        skip, on_skipped = self.skip, self.on_skipped
        while p < stop:
            if stop - p < 9:
                raise Bad("a chunk whose records end in the middle of one")
            op, length = _FRAME.unpack_from(mv, p)
            q = p + 9 + length
            if q > stop:
                raise Bad("a chunk record runs past the chunk")
            if op == MESSAGE:
                if length < _MSG.size:
                    raise Bad("a message record too short for its header")
                cid, seq, log_t, pub_t = _MSG.unpack_from(mv, p + 9)
                if cid in skip:
                    on_skipped(cid, log_t)
                    p = q
                    continue
                yield (
                    cid,
                    Message(
                        channel_id=cid,
                        log_time=log_t,
                        data=bytes(mv[p + 9 + _MSG.size : q]),
                        publish_time=pub_t,
                        sequence=seq,
                    ),
                )
            elif op == SCHEMA:
                self.on_schema(parse_schema(_Cur(mv, p + 9, q)))
            elif op == CHANNEL:
                self.on_channel(parse_channel(_Cur(mv, p + 9, q)))
            else:
                raise Bad(f"a {NAMES.get(op, f'opcode {op}')} record inside a chunk")
            p = q
        return True

    def _salvage(self, data) -> None:
        """Schema and channel records of a damaged chunk that still parse (unverified): later
        chunks may need them when no other copy exists."""
        mv = memoryview(data)
        p, stop = 0, len(mv)
        while stop - p >= 9:
            op, length = _FRAME.unpack_from(mv, p)
            q = p + 9 + length
            if q > stop or op not in (SCHEMA, CHANNEL, MESSAGE):
                return
            try:
                if op == SCHEMA:
                    sc = parse_schema(_Cur(mv, p + 9, q))
                    self.salvaged_schemas.setdefault(sc.id, sc)
                elif op == CHANNEL:
                    ch = parse_channel(_Cur(mv, p + 9, q))
                    self.salvaged_channels.setdefault(ch.id, ch)
            except Bad:
                return
            p = q

    def _message(self, c: _Cur) -> tuple[int, Message]:
        cid, seq, log_t, pub_t = _MSG.unpack_from(self.buf, c.take(_MSG.size))
        data = bytes(self.buf[c.pos : c.end])
        return cid, Message(
            channel_id=cid, log_time=log_t, data=data, publish_time=pub_t, sequence=seq
        )

    def _data_end(self, pos: int, c: _Cur) -> None:
        crc = c.u32()
        c.done()
        self.data_end_at = pos
        if crc != 0:
            view = memoryview(self.buf)
            self.data_crc_ok = zlib.crc32(view[:pos]) == crc
            if not self.data_crc_ok and bytes(view[:8]) != MAGIC:  # the magic alone?
                self.data_crc_ok = zlib.crc32(view[8:pos], zlib.crc32(MAGIC)) == crc
