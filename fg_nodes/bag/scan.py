"""Linear, truncation-tolerant scan of an MCAP file.

An MCAP file whose writer was killed ends somewhere inside its data section:
no summary, no footer, perhaps half a record.  :class:`LinearScan` reads it
record by record from the start and stops cleanly at the first record that is
incomplete or does not parse (bad length, bad CRC, bad compression), noting
where and why.  Chunks are opened and their schemas, channels and messages
yielded in file order.  Used by ``BagReader(recover=True)`` and by
:func:`fg_nodes.bag.reindex`.
"""

from __future__ import annotations

import io
import struct
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import (
    Attachment,
    AttachmentIndex,
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    McapRecord,
    Message,
    MessageIndex,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)
from mcap.stream_reader import breakup_chunk

from fg_nodes.bag.errors import BagCorruptError

MAGIC = b"\x89MCAP0\r\n"
_PREFIX = struct.Struct("<BQ")

_READERS: dict[int, Callable[[ReadDataStream, int], Any]] = {
    Opcode.HEADER: lambda s, n: Header.read(s),
    Opcode.FOOTER: lambda s, n: Footer.read(s),
    Opcode.SCHEMA: lambda s, n: Schema.read(s),
    Opcode.CHANNEL: lambda s, n: Channel.read(s),
    Opcode.MESSAGE: lambda s, n: Message.read(s, n),
    Opcode.CHUNK: lambda s, n: Chunk.read(s),
    Opcode.MESSAGE_INDEX: lambda s, n: MessageIndex.read(s),
    Opcode.CHUNK_INDEX: lambda s, n: ChunkIndex.read(s),
    Opcode.ATTACHMENT: lambda s, n: Attachment.read(s),
    Opcode.ATTACHMENT_INDEX: lambda s, n: AttachmentIndex.read(s),
    Opcode.STATISTICS: lambda s, n: Statistics.read(s),
    Opcode.METADATA: lambda s, n: Metadata.read(s),
    Opcode.METADATA_INDEX: lambda s, n: MetadataIndex.read(s),
    Opcode.SUMMARY_OFFSET: lambda s, n: SummaryOffset.read(s),
    Opcode.DATA_END: lambda s, n: DataEnd.read(s),
}


class LinearScan:
    """Iterate the records of an MCAP file in file order, stopping at the first broken one.

    After iteration: ``complete`` is True when the footer and closing magic were
    read; otherwise ``problem`` says what stopped the scan and ``good_offset``
    is the byte offset just past the last whole record.  A file that does not
    start with the MCAP magic raises :class:`BagCorruptError` at once.
    """

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path)
        self.complete = False
        self.problem: str | None = None
        self.good_offset = 0
        self.header: Header | None = None
        self.chunk_compression: str | None = None

    def __iter__(self) -> Iterator[McapRecord]:
        """Yield Header, Schema, Channel, Message, Metadata, ... records (chunks opened)."""
        with open(self.path, "rb") as fh:
            size = fh.seek(0, io.SEEK_END)
            fh.seek(0)
            magic = fh.read(len(MAGIC))
            if magic != MAGIC:
                raise BagCorruptError(f"{self.path}: not an MCAP file (bad magic {magic[:8]!r})")
            offset = len(MAGIC)
            self.good_offset = offset
            while True:
                prefix = fh.read(_PREFIX.size)
                if len(prefix) < _PREFIX.size:
                    self.problem = (
                        f"file ends at byte {size} without a footer"
                        if not prefix
                        else f"record header cut short at byte {offset}"
                    )
                    return
                opcode, length = _PREFIX.unpack(prefix)
                body_start = offset + _PREFIX.size
                if length > size - body_start:
                    self.problem = (
                        f"record (opcode 0x{opcode:02x}) at byte {offset} is cut short: "
                        f"{length} bytes declared, {size - body_start} left"
                    )
                    return
                body = fh.read(length)
                try:
                    record = self._parse(opcode, body)
                    inner = (
                        breakup_chunk(record, validate_crc=True)
                        if isinstance(record, Chunk)
                        else None
                    )
                except Exception as exc:  # any parse failure marks the end of good data
                    self.problem = (
                        f"record (opcode 0x{opcode:02x}) at byte {offset} is broken: "
                        f"{type(exc).__name__}: {exc}"
                    )
                    return
                offset = body_start + length
                self.good_offset = offset
                if isinstance(record, Header):
                    self.header = record
                elif isinstance(record, Chunk) and self.chunk_compression is None:
                    self.chunk_compression = record.compression
                if inner is not None:
                    yield from inner
                elif record is not None:
                    yield record
                if isinstance(record, Footer):
                    tail = fh.read(len(MAGIC))
                    if tail != MAGIC:
                        self.problem = f"footer at byte {offset - length - 9} lacks closing magic"
                        return
                    self.complete = True
                    return

    @staticmethod
    def _parse(opcode: int, body: bytes) -> McapRecord | None:
        reader = _READERS.get(opcode)
        if reader is None:
            return None  # unknown record types are skipped, as the MCAP spec asks
        stream = ReadDataStream(io.BytesIO(body))
        record: McapRecord = reader(stream, len(body))
        if stream.count > len(body):  # pragma: no cover - ReadDataStream stops at the end
            raise ValueError("record overruns its length")
        return record
