"""rosbag2 bag I/O with MCAP storage, in the format of ROS 2 Jazzy.

The layer knows nothing of the runtime: it writes and reads already-serialized
(CDR) messages with caller-given integer-nanosecond timestamps.

- :class:`BagWriter` writes a bag directory (``<name>_0.mcap`` + metadata.yaml v9),
  crash-safe up to its last flush;
- :class:`BagReader` reads ours and ``ros2 bag record`` bags, in log-time order;
- :func:`reindex` rebuilds a bag whose writer was killed.
"""

from fg_nodes.bag.errors import (
    BagClosedError,
    BagCorruptError,
    BagError,
    BagExistsError,
    BagMetadataError,
    BagMismatchError,
    BagMissingFileError,
    BagTimeError,
    BagTopicError,
    BagTruncatedError,
)
from fg_nodes.bag.metadata import BagMetadata, FileInformation, TopicMetadata, load_metadata
from fg_nodes.bag.qos import DurationDict, QosProfileDict, default_qos, qos_profile
from fg_nodes.bag.reader import BagInfo, BagMessage, BagReader, StorageFileInfo, TopicInfo
from fg_nodes.bag.reindex import ReindexResult, reindex
from fg_nodes.bag.writer import BagWriter

__all__ = [
    "BagClosedError",
    "BagCorruptError",
    "BagError",
    "BagExistsError",
    "BagInfo",
    "BagMessage",
    "BagMetadata",
    "BagMetadataError",
    "BagMismatchError",
    "BagMissingFileError",
    "BagReader",
    "BagTimeError",
    "BagTopicError",
    "BagTruncatedError",
    "BagWriter",
    "DurationDict",
    "FileInformation",
    "QosProfileDict",
    "ReindexResult",
    "StorageFileInfo",
    "TopicInfo",
    "TopicMetadata",
    "default_qos",
    "load_metadata",
    "qos_profile",
    "reindex",
]
