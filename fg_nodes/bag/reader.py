"""Read rosbag2 MCAP bags: ours and those written by ``ros2 bag record -s mcap``.

:class:`BagReader` checks metadata.yaml against the MCAP summary when it opens
a bag, iterates ``(topic, type_name, log_time_ns, data)`` in log-time order and
summarises the bag with :meth:`BagReader.info`.  Problems raise a
:class:`~fg_nodes.bag.errors.BagError` subclass naming the file:

- no metadata.yaml or a listed .mcap missing: :class:`BagMissingFileError`;
- malformed or unsupported metadata: :class:`BagMetadataError`;
- a .mcap without footer (writer killed): :class:`BagTruncatedError`, unless
  ``recover=True``, which reads every whole record up to the first broken one;
- bad magic, bad records, CRC mismatch: :class:`BagCorruptError`;
- metadata and .mcap disagreeing on topics, types or counts: :class:`BagMismatchError`.
"""

from __future__ import annotations

import heapq
import io
import itertools
import struct
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path, PurePath
from types import TracebackType
from typing import NamedTuple

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.reader import SeekingReader
from mcap.records import Channel, Chunk, ChunkIndex, Header, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk
from mcap.summary import Summary

from fg_nodes.bag.errors import (
    BagCorruptError,
    BagMetadataError,
    BagMismatchError,
    BagMissingFileError,
    BagTopicError,
    BagTruncatedError,
)
from fg_nodes.bag.metadata import BagMetadata, TopicMetadata, load_metadata, parse_qos_text
from fg_nodes.bag.qos import QosProfileDict
from fg_nodes.bag.scan import MAGIC, LinearScan


class BagMessage(NamedTuple):
    """One recorded message: topic, ROS type, log time (ns), serialized bytes."""

    topic: str
    type_name: str
    log_time_ns: int
    data: bytes


@dataclass(frozen=True)
class TopicInfo:
    """A topic of a bag with its message count, QoS, RIHS01 hash and ``ros2msg`` definition."""

    name: str
    type: str
    serialization_format: str
    message_count: int
    offered_qos_profiles: tuple[QosProfileDict, ...]
    type_description_hash: str
    msgdef: str


@dataclass(frozen=True)
class StorageFileInfo:
    """One storage file: path, size in bytes, message count, first log time and span (ns)."""

    path: Path
    size_bytes: int
    message_count: int
    starting_time_ns: int
    duration_ns: int


@dataclass(frozen=True)
class BagInfo:
    """Summary of a bag, as ``ros2 bag info`` reports it.

    Times are integer ns since the epoch (``start_ns``/``end_ns`` are the first
    and last log times, ``duration_ns = end_ns - start_ns``); sizes are bytes.
    ``recovered`` is True when the bag was read with ``recover=True`` from a
    truncated file, ``problems`` then lists what stopped each file's scan.
    """

    path: Path
    storage_identifier: str
    ros_distro: str
    files: tuple[StorageFileInfo, ...]
    size_bytes: int
    message_count: int
    start_ns: int
    end_ns: int
    duration_ns: int
    topics: tuple[TopicInfo, ...]
    compression_format: str
    compression_mode: str
    custom_data: dict[str, str] | None
    recovered: bool = False
    problems: tuple[str, ...] = ()


class Recovered(NamedTuple):
    """What a linear scan of one MCAP file could read (records in file order)."""

    schemas: dict[int, Schema]
    channels: dict[int, Channel]
    messages: list[Message]
    metadata: list[Metadata]
    problem: str | None
    header: Header | None
    chunk_compression: str | None
    good_offset: int


def _is_complete(path: Path) -> bool:
    with open(path, "rb") as fh:
        head = fh.read(len(MAGIC))
        if head != MAGIC:
            raise BagCorruptError(f"{path}: not an MCAP file (bad magic {head!r})")
        size = fh.seek(0, io.SEEK_END)
        if size < 2 * len(MAGIC) + 9:
            return False
        fh.seek(-len(MAGIC), io.SEEK_END)
        return fh.read(len(MAGIC)) == MAGIC


def read_summary(path: Path) -> Summary:
    """Return the MCAP summary of a complete file, raising BagTruncatedError/BagCorruptError."""
    if not path.is_file():
        raise BagMissingFileError(f"{path}: storage file is missing")
    if not _is_complete(path):
        raise BagTruncatedError(
            f"{path}: MCAP file is truncated (no footer; was the writer killed?). "
            "Read it as far as it goes with --recover ('fg bag info --recover', 'fg bag report"
            " --recover';"
            " BagReader(path, recover=True) in Python) or rebuild it with 'fg bag reindex'"
        )
    try:
        with open(path, "rb") as fh:
            summary = SeekingReader(fh, validate_crcs=True).get_summary()
    except (McapError, struct.error, ValueError, EOFError, KeyError) as exc:
        raise BagCorruptError(f"{path}: MCAP summary is unreadable: {exc}") from exc
    if summary is None:
        raise BagCorruptError(f"{path}: MCAP file has no summary section (no index)")
    return summary


def recover_file(path: Path) -> Recovered:
    """Read every whole record of a (possibly truncated) MCAP file, in file order."""
    scan = LinearScan(path)
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    messages: list[Message] = []
    metadata: list[Metadata] = []
    for record in scan:
        if isinstance(record, Message):
            if record.channel_id in channels:
                messages.append(record)
        elif isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            channels[record.id] = record
        elif isinstance(record, Metadata):
            metadata.append(record)
    return Recovered(
        schemas,
        channels,
        messages,
        metadata,
        None if scan.complete else scan.problem,
        scan.header,
        scan.chunk_compression,
        scan.good_offset,
    )


def topic_from_channel(channel: Channel, schema: Schema | None, source: str) -> TopicMetadata:
    """Rebuild a topic's metadata from its MCAP channel (QoS and hash live in its metadata)."""
    return TopicMetadata(
        name=channel.topic,
        type=schema.name if schema is not None else "",
        serialization_format=channel.message_encoding,
        offered_qos_profiles=parse_qos_text(
            channel.metadata.get("offered_qos_profiles", ""), f"{source}: channel {channel.topic}"
        ),
        type_description_hash=channel.metadata.get("topic_type_hash", ""),
    )


def _chunks_in_order(summary: Summary) -> list[ChunkIndex] | None:
    """Chunk indexes in file order if their time ranges do not overlap, else None.

    Then reading chunk after chunk (each sorted in itself) gives log-time order,
    the same order (ties in file order) as mcap's indexed reader, much faster.
    """
    if not summary.chunk_indexes:
        return None
    ordered = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
    for a, b in itertools.pairwise(ordered):
        if b.message_start_time < a.message_end_time:
            return None
    return ordered


class BagReader:
    """Read a rosbag2 bag directory with MCAP storage.

    Args:
        path: the bag directory (holding metadata.yaml), or a single ``.mcap``
            file inside one.
        recover: read a truncated storage file (writer killed) up to its first
            broken record instead of raising :class:`BagTruncatedError`; counts
            then come from what was read, not from metadata.yaml.
    """

    def __init__(self, path: Path | str, *, recover: bool = False) -> None:
        p = Path(path)
        if p.suffix == ".mcap" and p.is_file():
            p = p.parent
        self.path = p
        self.recover = recover
        self.metadata: BagMetadata = load_metadata(p)
        md = self.metadata
        src = p / "metadata.yaml"
        if md.storage_identifier != "mcap":
            raise BagMetadataError(
                f"{src}: storage_identifier {md.storage_identifier!r} is not supported (mcap only)"
            )
        if md.compression_mode and md.compression_mode.lower() != "none":
            raise BagMetadataError(
                f"{src}: rosbag2 {md.compression_mode} compression "
                f"({md.compression_format}) is not supported; MCAP chunk compression is"
            )
        if not md.relative_file_paths:
            raise BagMetadataError(f"{src}: relative_file_paths lists no storage file")
        self.files = tuple(p / PurePath(x).name for x in md.relative_file_paths)
        for f in self.files:
            if not f.is_file():
                raise BagMissingFileError(f"{f}: storage file listed in {src} is missing")
        self._summaries: dict[Path, Summary] = {}
        self._recovered: dict[Path, Recovered] = {}
        for f in self.files:
            try:
                self._summaries[f] = read_summary(f)
            except BagTruncatedError:
                if not recover:
                    raise
                self._recovered[f] = recover_file(f)
        self._topics = self._build_topics()

    # -- opening checks --------------------------------------------------------------------
    def _file_channels(self, f: Path) -> tuple[dict[int, Schema], dict[int, Channel]]:
        if f in self._summaries:
            s = self._summaries[f]
            return dict(s.schemas), dict(s.channels)
        r = self._recovered[f]
        return r.schemas, r.channels

    def _file_counts(self, f: Path) -> dict[str, int] | None:
        _schemas, channels = self._file_channels(f)
        counts: dict[str, int] = {}
        if f in self._summaries:
            stats = self._summaries[f].statistics
            if stats is None:
                return None
            for cid, n in stats.channel_message_counts.items():
                if cid not in channels:
                    raise BagCorruptError(f"{f}: statistics name unknown channel {cid}")
                topic = channels[cid].topic
                counts[topic] = counts.get(topic, 0) + n
        else:
            for m in self._recovered[f].messages:
                topic = channels[m.channel_id].topic
                counts[topic] = counts.get(topic, 0) + 1
        return counts

    def _build_topics(self) -> dict[str, TopicInfo]:
        md = self.metadata
        src = self.path / "metadata.yaml"
        meta_topics = {t.name: (t, n) for t, n in md.topics}
        mcap_types: dict[str, str] = {}
        msgdefs: dict[str, str] = {}
        counts: dict[str, int] = {}
        have_counts = True
        for f in self.files:
            schemas, channels = self._file_channels(f)
            for ch in channels.values():
                schema = schemas.get(ch.schema_id)
                type_name = schema.name if schema is not None else ""
                if ch.topic in mcap_types and mcap_types[ch.topic] != type_name:
                    raise BagMismatchError(
                        f"{f}: topic {ch.topic} has type {type_name}, elsewhere "
                        f"{mcap_types[ch.topic]}"
                    )
                mcap_types[ch.topic] = type_name
                if schema is not None:
                    msgdefs.setdefault(ch.topic, schema.data.decode("utf-8", "replace"))
            fc = self._file_counts(f)
            if fc is None:
                have_counts = False
            else:
                for k, v in fc.items():
                    counts[k] = counts.get(k, 0) + v
        recovered = bool(self._recovered)
        for f in self._recovered:
            schemas, channels = self._file_channels(f)
            for ch in channels.values():
                if ch.topic not in meta_topics:
                    meta_topics[ch.topic] = (
                        topic_from_channel(ch, schemas.get(ch.schema_id), str(f)),
                        0,
                    )
        for name, type_name in mcap_types.items():
            if name not in meta_topics:
                raise BagMismatchError(
                    f"{src}: topic {name} is in the MCAP file but not in metadata.yaml"
                )
            meta_type = meta_topics[name][0].type
            if type_name and type_name != meta_type:
                raise BagMismatchError(
                    f"{src}: topic {name} has type {meta_type} but the MCAP schema says {type_name}"
                )
        for name, (_t, n) in meta_topics.items():
            if name not in mcap_types and n > 0 and not recovered:
                raise BagMismatchError(
                    f"{src}: topic {name} has {n} messages in metadata.yaml but no MCAP channel"
                )
            if have_counts and not recovered and counts.get(name, 0) != n:
                raise BagMismatchError(
                    f"{src}: topic {name}: metadata.yaml counts {n} messages, "
                    f"the MCAP files hold {counts.get(name, 0)}"
                )
        if have_counts and not recovered and sum(counts.values()) != md.message_count:
            raise BagMismatchError(
                f"{src}: message_count {md.message_count} differs from the "
                f"{sum(counts.values())} messages in the MCAP files"
            )
        out: dict[str, TopicInfo] = {}
        for name, (t, n) in meta_topics.items():
            out[name] = TopicInfo(
                name=name,
                type=t.type,
                serialization_format=t.serialization_format,
                message_count=counts.get(name, 0) if (recovered or not have_counts) else n,
                offered_qos_profiles=t.offered_qos_profiles,
                type_description_hash=t.type_description_hash,
                msgdef=msgdefs.get(name, ""),
            )
        return out

    # -- queries ---------------------------------------------------------------------------
    def topics(self) -> dict[str, TopicInfo]:
        """Return the topics of the bag by name, in metadata.yaml order."""
        return dict(self._topics)

    def _file_messages(self, f: Path, topics: set[str] | None) -> Iterator[BagMessage]:
        schemas, channels = self._file_channels(f)
        types = {
            cid: (schemas[ch.schema_id].name if ch.schema_id in schemas else "")
            for cid, ch in channels.items()
        }
        if f in self._recovered:
            msgs = sorted(self._recovered[f].messages, key=lambda m: m.log_time)
            for m in msgs:
                ch = channels[m.channel_id]
                if topics is None or ch.topic in topics:
                    yield BagMessage(ch.topic, types[m.channel_id], m.log_time, m.data)
            return
        summary = self._summaries[f]
        wanted = (
            None if topics is None else {cid for cid, ch in channels.items() if ch.topic in topics}
        )
        try:
            with open(f, "rb") as fh:
                ordered = _chunks_in_order(summary)
                if ordered is None:
                    reader = SeekingReader(fh, validate_crcs=True)
                    for _schema, channel, message in reader.iter_messages(
                        topics=sorted(topics) if topics is not None else None, log_time_order=True
                    ):
                        yield BagMessage(
                            channel.topic, types[channel.id], message.log_time, message.data
                        )
                    return
                for ci in ordered:
                    if (
                        wanted is not None
                        and ci.message_index_offsets
                        and not wanted.intersection(ci.message_index_offsets)
                    ):
                        continue
                    fh.seek(ci.chunk_start_offset + 9)
                    chunk = Chunk.read(ReadDataStream(fh))
                    msgs = [
                        r
                        for r in breakup_chunk(chunk, validate_crc=True)
                        if isinstance(r, Message) and (wanted is None or r.channel_id in wanted)
                    ]
                    if any(a.log_time > b.log_time for a, b in itertools.pairwise(msgs)):
                        msgs.sort(key=lambda m: m.log_time)
                    for m in msgs:
                        ch = channels[m.channel_id]
                        yield BagMessage(ch.topic, types[m.channel_id], m.log_time, m.data)
        except (McapError, struct.error, ValueError, EOFError, KeyError) as exc:
            raise BagCorruptError(
                f"{f}: cannot read messages: {type(exc).__name__}: {exc}"
            ) from exc

    def messages(self, topics: Iterable[str] | str | None = None) -> Iterator[BagMessage]:
        """Iterate messages in log-time order, optionally only those of ``topics``.

        Raises :class:`BagTopicError` for a topic the bag does not have.
        """
        wanted: set[str] | None
        if topics is None:
            wanted = None
        else:
            wanted = {topics} if isinstance(topics, str) else set(topics)
            unknown = sorted(wanted - set(self._topics))
            if unknown:
                raise BagTopicError(
                    f"{self.path}: no topic {', '.join(unknown)} in the bag "
                    f"(topics: {', '.join(self._topics) or 'none'})"
                )
        streams = [self._file_messages(f, wanted) for f in self.files]
        if len(streams) == 1:
            yield from streams[0]
        else:
            yield from heapq.merge(*streams, key=lambda m: m.log_time_ns)

    def __iter__(self) -> Iterator[BagMessage]:
        """Iterate all messages in log-time order."""
        return self.messages()

    def info(self) -> BagInfo:
        """Return the bag summary (duration, start, end, counts, types, QoS, size, storage)."""
        md = self.metadata
        files: list[StorageFileInfo] = []
        problems: list[str] = []
        start, end, total = 2**63 - 1, 0, 0
        for f in self.files:
            size = f.stat().st_size
            if f in self._summaries:
                stats = self._summaries[f].statistics
                if stats is not None:
                    n, s, e = stats.message_count, stats.message_start_time, stats.message_end_time
                else:
                    entry = next((x for x in md.files if PurePath(x.path).name == f.name), None)
                    n = entry.message_count if entry else 0
                    s = entry.starting_time_ns if entry else 0
                    e = s + (entry.duration_ns if entry else 0)
            else:
                rec = self._recovered[f]
                n = len(rec.messages)
                s = min((m.log_time for m in rec.messages), default=0)
                e = max((m.log_time for m in rec.messages), default=0)
                if rec.problem:
                    problems.append(f"{f}: {rec.problem}")
            files.append(StorageFileInfo(f, size, n, s if n else 0, e - s if n else 0))
            if n:
                start, end = min(start, s), max(end, e)
            total += n
        if not total:
            start = end = 0
        return BagInfo(
            path=self.path,
            storage_identifier=md.storage_identifier,
            ros_distro=md.ros_distro,
            files=tuple(files),
            size_bytes=sum(x.size_bytes for x in files),
            message_count=total,
            start_ns=start,
            end_ns=end,
            duration_ns=end - start,
            topics=tuple(self._topics.values()),
            compression_format=md.compression_format,
            compression_mode=md.compression_mode,
            custom_data=dict(md.custom_data) if md.custom_data else None,
            recovered=bool(self._recovered),
            problems=tuple(problems),
        )

    def close(self) -> None:
        """Release what the reader holds (files are opened per iteration, so little)."""
        self._recovered.clear()

    def __enter__(self) -> BagReader:
        """Return the reader itself."""
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Close the reader."""
        self.close()
