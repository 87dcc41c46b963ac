"""Write rosbag2 bags (MCAP storage, Jazzy metadata version 9) from serialized messages.

The writer knows nothing of the runtime: it takes already-serialized CDR bytes
and the caller's timestamps (integer ns).  It never reads a clock, so the same
calls give byte-identical files.

Layout, as ``ros2 bag record -s mcap`` writes it (compare
``tests/fixtures/jazzy_sample``): a bag directory ``path/`` holding
``<name>_0.mcap`` (profile ``ros2``, ``ros2msg`` schemas, channel metadata
``offered_qos_profiles`` and ``topic_type_hash``, a ``rosbag2`` metadata record
at the start and a final one at the end, chunk and message indexes, statistics
and summary offsets) and ``metadata.yaml``.

Crash safety: metadata.yaml is written when the bag is opened and rewritten
atomically (temporary file + rename) at every flush; a flush closes the
current MCAP chunk and hands it to the OS.  A flush happens whenever the log
time has advanced ``flush_period_s`` since the last one, or ``flush_messages``
messages have been written since.  A process killed by SIGKILL therefore
leaves every chunk up to the last flush on disk, and metadata.yaml describing
them; the .mcap lacks its summary and footer until :func:`fg_nodes.bag.reindex`
rebuilds it (or ``BagReader(path, recover=True)`` reads it as it is).
"""

from __future__ import annotations

import os
import re
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from types import TracebackType
from typing import IO

from mcap.writer import CompressionType, IndexType
from mcap.writer import Writer as McapWriter

from fg_nodes.bag.errors import (
    BagClosedError,
    BagError,
    BagExistsError,
    BagTimeError,
    BagTopicError,
)
from fg_nodes.bag.metadata import (
    EMPTY_START_NS,
    BagMetadata,
    FileInformation,
    TopicMetadata,
    qos_list_yaml,
    write_metadata,
)
from fg_nodes.bag.qos import QosProfileDict, default_qos, validate_qos

#: rosbag2's default MCAP chunk size (bytes of uncompressed records per chunk).
DEFAULT_CHUNK_SIZE = 768 * 1024

_COMPRESSION = {
    None: CompressionType.NONE,
    "": CompressionType.NONE,
    "none": CompressionType.NONE,
    "zstd": CompressionType.ZSTD,
    "lz4": CompressionType.LZ4,
}

#: Chunk, message and metadata indexes; no attachment index group (as rosbag2 writes it).
_INDEX_TYPES = IndexType.CHUNK | IndexType.MESSAGE | IndexType.METADATA

_TYPE_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*/(msg|srv|action)/[A-Z][A-Za-z0-9_]*$")
_TOPIC_RE = re.compile(r"^/?[A-Za-z_~{][A-Za-z0-9_/{}~]*$")
_HASH_RE = re.compile(r"^RIHS01_[0-9a-f]{64}$")


def _library_id() -> str:
    try:
        mcap_version = version("mcap")
    except PackageNotFoundError:  # pragma: no cover - mcap is a dependency
        mcap_version = "unknown"
    try:
        own = version("fg_nodes")
    except PackageNotFoundError:  # pragma: no cover - running from an uninstalled tree
        own = "0"
    return f"fg_nodes {own}; mcap-python {mcap_version}"


class _Topic:
    __slots__ = ("channel_id", "count", "meta")

    def __init__(self, meta: TopicMetadata, channel_id: int) -> None:
        self.meta = meta
        self.channel_id = channel_id
        self.count = 0


class BagWriter:
    """Write one rosbag2 MCAP bag directory.

    Args:
        path: bag directory to create; it must not exist (bags are never overwritten).
            The storage file is ``path/<path.name>_0.mcap``.
        chunk_size: MCAP chunk size in bytes (uncompressed records per chunk).
        compression: MCAP chunk compression: None, ``"zstd"`` or ``"lz4"``.  This is
            storage-level compression, as with ``ros2 bag record -s mcap
            --storage-preset-profile zstd_fast``; metadata compression stays "".
        ros_distro: the ``ros_distro`` written into metadata.
        flush_period_s: flush (chunk to disk, metadata.yaml rewritten) whenever the
            log time advances this many seconds since the last flush.
        flush_messages: also flush after this many messages since the last flush.
        fsync: also fsync at each flush (survives an OS crash, not only a killed process).
        custom_data: string map written as metadata ``custom_data``.

    Use as a context manager, or call :meth:`close`.
    """

    def __init__(
        self,
        path: Path | str,
        *,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        compression: str | None = None,
        ros_distro: str = "jazzy",
        flush_period_s: float = 1.0,
        flush_messages: int = 10_000,
        fsync: bool = False,
        custom_data: dict[str, str] | None = None,
    ) -> None:
        self._path = Path(path)
        if not isinstance(chunk_size, int) or chunk_size <= 0:
            raise BagError(f"{self._path}: chunk_size must be a positive integer of bytes")
        key = compression.lower() if isinstance(compression, str) else compression
        if key not in _COMPRESSION:
            raise BagError(
                f"{self._path}: unknown compression {compression!r} (use None, 'zstd' or 'lz4')"
            )
        if not flush_period_s > 0.0:
            raise BagError(f"{self._path}: flush_period_s must be > 0 s, got {flush_period_s!r}")
        if not isinstance(flush_messages, int) or flush_messages <= 0:
            raise BagError(f"{self._path}: flush_messages must be a positive integer")
        if custom_data is not None and not all(
            isinstance(k, str) and isinstance(v, str) for k, v in custom_data.items()
        ):
            raise BagError(f"{self._path}: custom_data must map strings to strings")
        if self._path.exists():
            raise BagExistsError(f"{self._path}: already exists; a bag is never overwritten")
        parent = self._path.parent
        if not parent.is_dir():
            raise BagError(f"{self._path}: parent directory {parent} does not exist")

        self._ros_distro = ros_distro
        self._flush_period_ns = round(flush_period_s * 1e9)
        self._flush_messages = flush_messages
        self._fsync = fsync
        self._custom_data = dict(custom_data) if custom_data else None
        self._file_name = f"{self._path.name}_0.mcap"
        self._topics: dict[str, _Topic] = {}
        self._schemas: dict[str, tuple[int, str]] = {}
        self._count = 0
        self._start_ns = EMPTY_START_NS
        self._end_ns = 0
        self._last_flush_ns: int | None = None
        self._since_flush = 0
        self._closed = False

        try:
            os.mkdir(self._path)
        except OSError as exc:
            raise BagError(f"{self._path}: cannot create the bag directory: {exc}") from exc
        self._stream: IO[bytes] = open(self._path / self._file_name, "xb")  # noqa: SIM115
        try:
            self._mcap = McapWriter(
                self._stream,
                chunk_size=chunk_size,
                compression=_COMPRESSION[key],
                index_types=_INDEX_TYPES,
                repeat_channels=True,
                repeat_schemas=True,
                use_chunking=True,
                use_statistics=True,
                use_summary_offsets=True,
                enable_crcs=True,
                enable_data_crcs=True,
            )
            self._mcap.start(profile="ros2", library=_library_id())
            self._mcap.add_metadata(
                "rosbag2", {"serialized_metadata": self.metadata().serialized()}
            )
            self._mcap.flush()
            self._write_metadata_file()
        except Exception as exc:
            self._stream.close()
            self._closed = True
            for leftover in self._path.iterdir():
                leftover.unlink()
            self._path.rmdir()
            raise BagError(f"{self._path}: cannot start the bag: {exc}") from exc

    # -- properties ---------------------------------------------------------------------------
    @property
    def path(self) -> Path:
        """The bag directory."""
        return self._path

    @property
    def storage_path(self) -> Path:
        """The .mcap storage file."""
        return self._path / self._file_name

    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return self._count

    @property
    def closed(self) -> bool:
        """True once :meth:`close` has run."""
        return self._closed

    # -- writing ------------------------------------------------------------------------------
    def _check_open(self) -> None:
        if self._closed:
            raise BagClosedError(f"{self._path}: bag writer is closed")

    def add_topic(
        self,
        name: str,
        type_name: str,
        msgdef: str,
        *,
        qos: list[QosProfileDict] | None = None,
        type_hash: str = "",
        serialization_format: str = "cdr",
    ) -> None:
        """Register a topic before writing to it.

        Args:
            name: topic name, e.g. ``/fg/joint_states``.
            type_name: ROS type, e.g. ``sensor_msgs/msg/JointState``.
            msgdef: the ``ros2msg`` definition text (the type's .msg followed by its
                dependencies, each after a ``====`` line and ``MSG: pkg/Type``).
            qos: offered QoS profiles (default: one :func:`default_qos` profile).
            type_hash: the RIHS01 type description hash (``RIHS01_<64 hex>``) or "".
            serialization_format: message encoding, ``cdr`` for ROS 2.

        Registering the same topic again with identical arguments is a no-op;
        with different ones it raises :class:`BagTopicError`.
        """
        self._check_open()
        where = f"{self._path}: topic {name!r}"
        if not isinstance(name, str) or not _TOPIC_RE.match(name) or "//" in name:
            raise BagTopicError(f"{where}: not a valid ROS topic name")
        if not isinstance(type_name, str) or not _TYPE_RE.match(type_name):
            raise BagTopicError(f"{where}: type {type_name!r} is not of the form package/msg/Type")
        if not isinstance(msgdef, str):
            raise BagTopicError(f"{where}: msgdef must be the message definition text")
        if not isinstance(type_hash, str) or (type_hash and not _HASH_RE.match(type_hash)):
            raise BagTopicError(f"{where}: type_hash {type_hash!r} is not RIHS01_<64 hex digits>")
        if not isinstance(serialization_format, str) or not serialization_format:
            raise BagTopicError(f"{where}: serialization_format must be a non-empty string")
        profiles = [default_qos()] if qos is None else [validate_qos(q) for q in qos]
        meta = TopicMetadata(
            name=name,
            type=type_name,
            serialization_format=serialization_format,
            offered_qos_profiles=tuple(profiles),
            type_description_hash=type_hash,
        )
        if name in self._topics:
            if self._topics[name].meta != meta:
                raise BagTopicError(f"{where}: already added with other type, QoS or hash")
            return
        if type_name in self._schemas:
            schema_id, known = self._schemas[type_name]
            if known != msgdef:
                raise BagTopicError(
                    f"{where}: type {type_name} was added before with another definition"
                )
        else:
            schema_id = self._mcap.register_schema(
                name=type_name, encoding="ros2msg", data=msgdef.encode("utf-8")
            )
            self._schemas[type_name] = (schema_id, msgdef)
        channel_id = self._mcap.register_channel(
            topic=name,
            message_encoding=serialization_format,
            schema_id=schema_id,
            metadata={
                "offered_qos_profiles": qos_list_yaml(profiles),
                "topic_type_hash": type_hash,
            },
        )
        self._topics[name] = _Topic(meta, channel_id)
        self._write_metadata_file()

    def write(
        self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int | None = None
    ) -> None:
        """Append one serialized message.

        Args:
            topic: a topic registered with :meth:`add_topic`.
            data: the serialized message (CDR bytes including the 4-byte header).
            log_time_ns: receive/record time in ns; never less than the previous one.
            publish_time_ns: publish time in ns (default: ``log_time_ns``).
        """
        self._check_open()
        entry = self._topics.get(topic)
        if entry is None:
            known = ", ".join(sorted(self._topics)) or "none"
            raise BagTopicError(
                f"{self._path}: topic {topic!r} was not added (known topics: {known})"
            )
        if not isinstance(data, bytes | bytearray | memoryview):
            raise BagError(f"{self._path}: data for {topic} must be bytes, got {type(data)}")
        for label, value in (("log_time_ns", log_time_ns), ("publish_time_ns", publish_time_ns)):
            if value is None:
                continue
            if not isinstance(value, int) or isinstance(value, bool):
                raise BagTimeError(f"{self._path}: {label} must be an integer of ns, got {value!r}")
            if not 0 <= value < 2**63:
                raise BagTimeError(f"{self._path}: {label} {value} is outside 0..2^63-1 ns")
        if self._count and log_time_ns < self._end_ns:
            raise BagTimeError(
                f"{self._path}: log time goes back on {topic}: {log_time_ns} ns after "
                f"{self._end_ns} ns (log times must be non-decreasing)"
            )
        self._mcap.add_message(
            channel_id=entry.channel_id,
            log_time=log_time_ns,
            data=bytes(data),
            publish_time=log_time_ns if publish_time_ns is None else publish_time_ns,
            sequence=0,
        )
        entry.count += 1
        if self._count == 0:
            self._start_ns = log_time_ns
            self._last_flush_ns = log_time_ns
        self._count += 1
        self._end_ns = log_time_ns
        self._since_flush += 1
        assert self._last_flush_ns is not None
        if (
            log_time_ns - self._last_flush_ns >= self._flush_period_ns
            or self._since_flush >= self._flush_messages
        ):
            self.flush()

    def flush(self) -> None:
        """Close the current chunk, hand everything to the OS, rewrite metadata.yaml."""
        self._check_open()
        self._mcap.flush()
        if self._fsync:
            os.fsync(self._stream.fileno())
        self._write_metadata_file()
        self._since_flush = 0
        self._last_flush_ns = self._end_ns if self._count else None

    def metadata(self) -> BagMetadata:
        """Return the bag's metadata for what has been written so far."""
        start = self._start_ns if self._count else EMPTY_START_NS
        duration = self._end_ns - self._start_ns if self._count else 0
        return BagMetadata(
            topics=tuple((t.meta, t.count) for t in self._topics.values()),
            relative_file_paths=(self._file_name,),
            files=(FileInformation(self._file_name, start, duration, self._count),),
            starting_time_ns=start,
            duration_ns=duration,
            message_count=self._count,
            custom_data=self._custom_data,
            ros_distro=self._ros_distro,
        )

    def _write_metadata_file(self) -> None:
        write_metadata(self._path, self.metadata(), fsync=self._fsync)

    def close(self) -> None:
        """Finish the MCAP file (final metadata record, summary, footer) and metadata.yaml.

        Closing twice is harmless.
        """
        if self._closed:
            return
        self._closed = True
        try:
            self._mcap.flush()
            self._mcap.add_metadata(
                "rosbag2", {"serialized_metadata": self.metadata().serialized()}
            )
            self._mcap.finish()
            self._stream.flush()
            if self._fsync:
                os.fsync(self._stream.fileno())
        finally:
            self._stream.close()
        self._write_metadata_file()

    def __enter__(self) -> BagWriter:
        """Return the writer itself."""
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Close the bag, also when the block raised (everything written stays readable)."""
        self.close()
