"""rosbag2 ``metadata.yaml`` (version 9, the Jazzy format): model, text form, parsing.

The text is emitted in yaml-cpp's style (see :mod:`fg_nodes.bag.yamlcpp`) so a
bag written here carries a metadata.yaml laid out exactly like one written by
``ros2 bag record``.  The same text, without the top-level
``rosbag2_bagfile_information`` key, goes into the MCAP ``rosbag2`` metadata
record under ``serialized_metadata``, as Jazzy's MCAP storage plugin does.
Times are integer nanoseconds.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from fg_nodes.bag import yamlcpp
from fg_nodes.bag.errors import BagMetadataError, BagMissingFileError, BagTopicError
from fg_nodes.bag.qos import QosProfileDict, validate_qos

METADATA_FILENAME = "metadata.yaml"
METADATA_VERSION = 9
TOP_KEY = "rosbag2_bagfile_information"
#: Start time rosbag2 writes for a bag without messages (INT64_MAX ns).
EMPTY_START_NS = 2**63 - 1


@dataclass(frozen=True)
class TopicMetadata:
    """One topic of a bag: name, ROS type, serialization format, offered QoS, RIHS01 hash."""

    name: str
    type: str
    serialization_format: str = "cdr"
    offered_qos_profiles: tuple[QosProfileDict, ...] = ()
    type_description_hash: str = ""

    def to_dict(self) -> dict[str, Any]:
        """Return the ``topic_metadata`` map of metadata.yaml."""
        return {
            "name": self.name,
            "type": self.type,
            "serialization_format": self.serialization_format,
            "offered_qos_profiles": [dict(q) for q in self.offered_qos_profiles],
            "type_description_hash": self.type_description_hash,
        }


@dataclass(frozen=True)
class FileInformation:
    """One storage file of a bag: relative path, first log time (ns), duration (ns), count."""

    path: str
    starting_time_ns: int
    duration_ns: int
    message_count: int

    def to_dict(self) -> dict[str, Any]:
        """Return the ``files`` entry of metadata.yaml."""
        return {
            "path": self.path,
            "starting_time": {"nanoseconds_since_epoch": self.starting_time_ns},
            "duration": {"nanoseconds": self.duration_ns},
            "message_count": self.message_count,
        }


@dataclass(frozen=True)
class BagMetadata:
    """The content of a version-9 metadata.yaml.

    ``starting_time_ns`` is the first message's log time and ``duration_ns`` the
    span to the last one (end = start + duration), both in ns; a bag without
    messages has start INT64_MAX and duration 0, as rosbag2 writes it.
    """

    topics: tuple[tuple[TopicMetadata, int], ...]
    relative_file_paths: tuple[str, ...]
    files: tuple[FileInformation, ...]
    starting_time_ns: int = EMPTY_START_NS
    duration_ns: int = 0
    message_count: int = 0
    storage_identifier: str = "mcap"
    compression_format: str = ""
    compression_mode: str = ""
    custom_data: Mapping[str, str] | None = None
    ros_distro: str = "jazzy"
    version: int = METADATA_VERSION
    extra: Mapping[str, Any] = field(default_factory=dict)

    @property
    def end_time_ns(self) -> int:
        """Log time of the last message in ns (0 for a bag without messages)."""
        return self.starting_time_ns + self.duration_ns if self.message_count else 0

    def topic_counts(self) -> dict[str, int]:
        """Return message count per topic name."""
        return {t.name: n for t, n in self.topics}

    def to_dict(self) -> dict[str, Any]:
        """Return the map under ``rosbag2_bagfile_information``, keys in Jazzy's order."""
        return {
            "version": self.version,
            "storage_identifier": self.storage_identifier,
            "duration": {"nanoseconds": self.duration_ns},
            "starting_time": {"nanoseconds_since_epoch": self.starting_time_ns},
            "message_count": self.message_count,
            "topics_with_message_count": [
                {"topic_metadata": t.to_dict(), "message_count": n} for t, n in self.topics
            ],
            "compression_format": self.compression_format,
            "compression_mode": self.compression_mode,
            "relative_file_paths": list(self.relative_file_paths),
            "files": [f.to_dict() for f in self.files],
            "custom_data": dict(self.custom_data) if self.custom_data else None,
            "ros_distro": self.ros_distro,
        }

    def serialized(self) -> str:
        """Return the text Jazzy stores in the MCAP ``rosbag2`` metadata record."""
        return yamlcpp.dump(self.to_dict())

    def to_yaml(self) -> str:
        """Return the full metadata.yaml text (yaml-cpp style, no trailing newline)."""
        return yamlcpp.dump({TOP_KEY: self.to_dict()})


def qos_list_yaml(profiles: Sequence[QosProfileDict]) -> str:
    """Return the ``offered_qos_profiles`` MCAP channel metadata text for ``profiles``."""
    return yamlcpp.dump([dict(p) for p in profiles])


def write_metadata(bag_dir: Path, metadata: BagMetadata, *, fsync: bool = False) -> Path:
    """Write ``bag_dir/metadata.yaml`` atomically (temporary file, then rename); return its path.

    A reader never sees a half-written file: either the old or the new text.
    """
    target = bag_dir / METADATA_FILENAME
    tmp = bag_dir / (METADATA_FILENAME + ".tmp")
    data = metadata.to_yaml().encode("utf-8")
    with open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        if fsync:
            os.fsync(fh.fileno())
    os.replace(tmp, target)
    return target


def _req(d: Mapping[str, Any], key: str, where: str) -> Any:
    if not isinstance(d, Mapping):
        raise BagMetadataError(f"{where}: expected a map, got {type(d).__name__}")
    if key not in d:
        raise BagMetadataError(f"{where}: key {key!r} is missing")
    return d[key]


def _int(value: Any, where: str) -> int:
    if not isinstance(value, int) or isinstance(value, bool):
        raise BagMetadataError(f"{where}: expected an integer, got {value!r}")
    return value


def _str(value: Any, where: str) -> str:
    if value is None:
        return ""
    if not isinstance(value, str):
        raise BagMetadataError(f"{where}: expected a string, got {value!r}")
    return value


def _parse_qos(value: Any, where: str) -> tuple[QosProfileDict, ...]:
    if value is None or value == "":
        return ()
    if isinstance(value, str):  # version <= 8 stored the list as a YAML string
        try:
            value = yaml.safe_load(value)
        except yaml.YAMLError as exc:
            raise BagMetadataError(f"{where}: offered_qos_profiles is not YAML: {exc}") from exc
        if value is None:
            return ()
    if not isinstance(value, list):
        raise BagMetadataError(f"{where}: offered_qos_profiles must be a list, got {value!r}")
    try:
        return tuple(validate_qos(q) for q in value)
    except BagTopicError as exc:
        raise BagMetadataError(f"{where}: {exc}") from exc


def parse_qos_text(text: str, where: str) -> tuple[QosProfileDict, ...]:
    """Parse the ``offered_qos_profiles`` YAML text of an MCAP channel (or a v<=8 bag)."""
    return _parse_qos(text, where)


def parse_metadata(document: Any, source: str) -> BagMetadata:
    """Build a :class:`BagMetadata` from a loaded metadata.yaml document.

    ``source`` names the file in error messages.  Raises :class:`BagMetadataError`.
    """
    info = _req(document, TOP_KEY, source)
    version = _int(_req(info, "version", source), f"{source}: version")
    if version < 4 or version > METADATA_VERSION:
        raise BagMetadataError(
            f"{source}: rosbag2 metadata version {version} is not supported (4..9)"
        )
    topics: list[tuple[TopicMetadata, int]] = []
    raw_topics = _req(info, "topics_with_message_count", source) or []
    if not isinstance(raw_topics, list):
        raise BagMetadataError(f"{source}: topics_with_message_count must be a list")
    for i, entry in enumerate(raw_topics):
        where = f"{source}: topics_with_message_count[{i}]"
        tm = _req(entry, "topic_metadata", where)
        topics.append(
            (
                TopicMetadata(
                    name=_str(_req(tm, "name", where), f"{where}.name"),
                    type=_str(_req(tm, "type", where), f"{where}.type"),
                    serialization_format=_str(
                        _req(tm, "serialization_format", where), f"{where}.serialization_format"
                    ),
                    offered_qos_profiles=_parse_qos(tm.get("offered_qos_profiles"), where),
                    type_description_hash=_str(tm.get("type_description_hash", ""), where),
                ),
                _int(_req(entry, "message_count", where), f"{where}.message_count"),
            )
        )
    files: list[FileInformation] = []
    for i, entry in enumerate(info.get("files") or []):
        where = f"{source}: files[{i}]"
        files.append(
            FileInformation(
                path=_str(_req(entry, "path", where), where),
                starting_time_ns=_int(
                    _req(_req(entry, "starting_time", where), "nanoseconds_since_epoch", where),
                    where,
                ),
                duration_ns=_int(_req(_req(entry, "duration", where), "nanoseconds", where), where),
                message_count=_int(_req(entry, "message_count", where), where),
            )
        )
    paths = _req(info, "relative_file_paths", source) or []
    if not isinstance(paths, list) or not all(isinstance(p, str) for p in paths):
        raise BagMetadataError(f"{source}: relative_file_paths must be a list of strings")
    custom = info.get("custom_data")
    if custom is not None and not isinstance(custom, Mapping):
        raise BagMetadataError(f"{source}: custom_data must be a map or ~")
    known = {
        "version",
        "storage_identifier",
        "duration",
        "starting_time",
        "message_count",
        "topics_with_message_count",
        "compression_format",
        "compression_mode",
        "relative_file_paths",
        "files",
        "custom_data",
        "ros_distro",
    }
    return BagMetadata(
        version=version,
        storage_identifier=_str(_req(info, "storage_identifier", source), source),
        duration_ns=_int(
            _req(_req(info, "duration", source), "nanoseconds", source), f"{source}: duration"
        ),
        starting_time_ns=_int(
            _req(_req(info, "starting_time", source), "nanoseconds_since_epoch", source),
            f"{source}: starting_time",
        ),
        message_count=_int(_req(info, "message_count", source), f"{source}: message_count"),
        topics=tuple(topics),
        compression_format=_str(info.get("compression_format", ""), source),
        compression_mode=_str(info.get("compression_mode", ""), source),
        relative_file_paths=tuple(paths),
        files=tuple(files),
        custom_data={str(k): str(v) for k, v in custom.items()} if custom else None,
        ros_distro=_str(info.get("ros_distro", ""), source),
        extra={k: v for k, v in info.items() if k not in known},
    )


def load_metadata(bag_dir: Path) -> BagMetadata:
    """Read and parse ``bag_dir/metadata.yaml``; raise a :class:`BagMetadataError` subclass."""
    path = Path(bag_dir) / METADATA_FILENAME
    if not Path(bag_dir).is_dir():
        raise BagMissingFileError(f"{bag_dir}: bag directory does not exist")
    if not path.is_file():
        raise BagMissingFileError(f"{path}: metadata.yaml is missing (try 'fg bag reindex')")
    try:
        document = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise BagMetadataError(f"{path}: cannot read: {exc}") from exc
    except yaml.YAMLError as exc:
        raise BagMetadataError(f"{path}: not valid YAML: {exc}") from exc
    return parse_metadata(document, str(path))
