"""Rebuild a bag after its writer was killed, like ``ros2 bag reindex``.

A killed :class:`~fg_nodes.bag.writer.BagWriter` leaves a .mcap without
summary and footer (and perhaps half a chunk at its end) and a metadata.yaml
from its last flush.  :func:`reindex` reads each storage file up to its first
broken record, rewrites any truncated file as a complete MCAP (same header,
schemas, channels, messages, a final ``rosbag2`` metadata record, indexes,
statistics, summary) and writes a fresh metadata.yaml computed from what the
files hold.  Topics, types, QoS and type hashes come from the MCAP schemas and
channels, so it works with metadata.yaml missing too.  Complete files are left
untouched.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path, PurePath
from typing import Any

import yaml
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter

from fg_nodes.bag.errors import BagError, BagMetadataError, BagMissingFileError
from fg_nodes.bag.metadata import (
    EMPTY_START_NS,
    BagMetadata,
    FileInformation,
    TopicMetadata,
    load_metadata,
    write_metadata,
)
from fg_nodes.bag.reader import Recovered, read_summary, recover_file, topic_from_channel
from fg_nodes.bag.scan import MAGIC
from fg_nodes.bag.writer import _INDEX_TYPES, DEFAULT_CHUNK_SIZE, _library_id

_COMPRESSION = {"": CompressionType.NONE, "zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4}


@dataclass(frozen=True)
class ReindexResult:
    """Outcome of :func:`reindex`: the new metadata, rebuilt files and what was lost.

    ``dropped_bytes`` counts the bytes after the last whole record of each
    rebuilt file (the part a killed writer left unfinished).
    """

    metadata: BagMetadata
    rebuilt_files: tuple[Path, ...]
    problems: tuple[str, ...]
    dropped_bytes: int


def _distro_from_records(records: Any) -> tuple[str | None, dict[str, str] | None]:
    """ros_distro and custom_data of the last ``rosbag2`` metadata record among ``records``."""
    for md in reversed(list(records)):
        if md.name != "rosbag2" or "serialized_metadata" not in md.metadata:
            continue
        try:
            doc = yaml.safe_load(md.metadata["serialized_metadata"])
        except yaml.YAMLError:
            continue
        if isinstance(doc, dict):
            custom = doc.get("custom_data")
            return (
                str(doc["ros_distro"]) if doc.get("ros_distro") else None,
                {str(k): str(v) for k, v in custom.items()} if isinstance(custom, dict) else None,
            )
    return None, None


def _metadata_records(path: Path) -> list[Any]:
    """The metadata records of a complete MCAP file (empty if they cannot be read)."""
    from mcap.reader import make_reader

    try:
        with open(path, "rb") as fh:
            return list(make_reader(fh).iter_metadata())
    except Exception:  # a record we cannot read only costs the custom data
        return []


def _storage_files(bag_dir: Path, old: BagMetadata | None) -> list[Path]:
    if old is not None and old.relative_file_paths:
        files = [bag_dir / PurePath(x).name for x in old.relative_file_paths]
        present = [f for f in files if f.is_file()]
        if present:
            return present
    return sorted(bag_dir.glob("*.mcap"))


def reindex(path: Path | str, *, ros_distro: str | None = None) -> ReindexResult:
    """Make a bag whole again after a crash; return the metadata written.

    Args:
        path: the bag directory.
        ros_distro: distro to record if neither metadata.yaml nor the MCAP
            ``rosbag2`` record names one (default ``jazzy``).

    Raises :class:`BagMissingFileError` when the directory or its .mcap files are
    missing and :class:`BagCorruptError` for a file that is not MCAP at all.
    """
    bag_dir = Path(path)
    if not bag_dir.is_dir():
        raise BagMissingFileError(f"{bag_dir}: bag directory does not exist")
    try:
        old: BagMetadata | None = load_metadata(bag_dir)
    except BagMetadataError:
        old = None
    files = _storage_files(bag_dir, old)
    if not files:
        raise BagMissingFileError(f"{bag_dir}: no .mcap storage file to reindex")

    topics: dict[str, TopicMetadata] = {}
    counts: dict[str, int] = {}
    file_infos: list[FileInformation] = []
    rebuilt: list[tuple[Path, Recovered]] = []
    problems: list[str] = []
    dropped = 0
    distro = old.ros_distro if old is not None and old.ros_distro else None
    custom = dict(old.custom_data) if old is not None and old.custom_data else None

    for f in files:
        size = f.stat().st_size
        with open(f, "rb") as fh:
            complete = fh.read(len(MAGIC)) == MAGIC and size > 2 * len(MAGIC)
            if complete:
                fh.seek(-len(MAGIC), os.SEEK_END)
                complete = fh.read(len(MAGIC)) == MAGIC
        summary = read_summary(f) if complete else None
        if summary is not None and summary.statistics is not None:
            if distro is None or custom is None:  # metadata.yaml lost: the file's own record
                d, c = _distro_from_records(_metadata_records(f))
                distro = distro or d
                custom = custom or c
            stats = summary.statistics
            for ch in summary.channels.values():
                topics.setdefault(
                    ch.topic, topic_from_channel(ch, summary.schemas.get(ch.schema_id), str(f))
                )
            for cid, n in stats.channel_message_counts.items():
                name = summary.channels[cid].topic
                counts[name] = counts.get(name, 0) + n
            n_all = stats.message_count
            start, end = stats.message_start_time, stats.message_end_time
        else:
            rec = recover_file(f)
            if rec.problem:
                problems.append(f"{f}: {rec.problem}")
            d, c = _distro_from_records(rec.metadata)
            distro = distro or d
            custom = custom or c
            for ch in rec.channels.values():
                topics.setdefault(
                    ch.topic, topic_from_channel(ch, rec.schemas.get(ch.schema_id), str(f))
                )
            for m in rec.messages:
                name = rec.channels[m.channel_id].topic
                counts[name] = counts.get(name, 0) + 1
            n_all = len(rec.messages)
            start = min((m.log_time for m in rec.messages), default=0)
            end = max((m.log_time for m in rec.messages), default=0)
            dropped += size - rec.good_offset
            rebuilt.append((f, rec))
        file_infos.append(
            FileInformation(
                f.name, start if n_all else EMPTY_START_NS, end - start if n_all else 0, n_all
            )
        )

    order = [t.name for t, _ in old.topics] if old is not None else []
    names = [n for n in order if n in topics] + [n for n in topics if n not in order]
    total = sum(fi.message_count for fi in file_infos)
    starts = [fi.starting_time_ns for fi in file_infos if fi.message_count]
    ends = [fi.starting_time_ns + fi.duration_ns for fi in file_infos if fi.message_count]
    start_all = min(starts) if starts else EMPTY_START_NS
    metadata = BagMetadata(
        topics=tuple((topics[n], counts.get(n, 0)) for n in names),
        relative_file_paths=tuple(fi.path for fi in file_infos),
        files=tuple(file_infos),
        starting_time_ns=start_all,
        duration_ns=max(ends) - start_all if starts else 0,
        message_count=total,
        custom_data=custom,
        ros_distro=distro or ros_distro or "jazzy",
    )
    for f, rec in rebuilt:
        _rewrite(f, rec, metadata)
    write_metadata(bag_dir, metadata)
    return ReindexResult(metadata, tuple(f for f, _ in rebuilt), tuple(problems), dropped)


def _rewrite(f: Path, rec: Recovered, metadata: BagMetadata) -> None:
    """Replace ``f`` by a complete MCAP holding the records recovered from it."""
    tmp = f.with_name(f.name + ".reindex")
    tmp.unlink(missing_ok=True)
    try:
        with open(tmp, "xb") as stream:
            writer = McapWriter(
                stream,
                chunk_size=DEFAULT_CHUNK_SIZE,
                compression=_COMPRESSION.get(rec.chunk_compression or "", CompressionType.NONE),
                index_types=_INDEX_TYPES,
                enable_crcs=True,
                enable_data_crcs=True,
            )
            header = rec.header
            writer.start(
                profile=header.profile if header is not None else "ros2",
                library=header.library if header is not None else _library_id(),
            )
            first = next((m for m in rec.metadata if m.name == "rosbag2"), None)
            if first is not None:
                writer.add_metadata(first.name, first.metadata)
            schema_ids = {
                sid: writer.register_schema(s.name, s.encoding, s.data)
                for sid, s in sorted(rec.schemas.items())
            }
            channel_ids = {
                cid: writer.register_channel(
                    ch.topic,
                    ch.message_encoding,
                    schema_ids.get(ch.schema_id, 0),
                    dict(ch.metadata),
                )
                for cid, ch in sorted(rec.channels.items())
            }
            for m in rec.messages:
                writer.add_message(
                    channel_ids[m.channel_id], m.log_time, m.data, m.publish_time, m.sequence
                )
            writer.flush()
            writer.add_metadata("rosbag2", {"serialized_metadata": metadata.serialized()})
            writer.finish()
        os.replace(tmp, f)
    except OSError as exc:
        raise BagError(f"{f}: cannot write the rebuilt file {tmp}: {exc}") from exc
