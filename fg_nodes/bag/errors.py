"""Exceptions of the bag layer.

Every error raised by :mod:`fg_nodes.bag` derives from :class:`BagError`, and
its message names the file and the problem.
"""

from __future__ import annotations


class BagError(Exception):
    """Base class of every error raised by the bag layer."""


class BagExistsError(BagError, FileExistsError):
    """The bag directory to be written already exists (bags are never overwritten)."""


class BagTopicError(BagError, ValueError):
    """A topic is unknown, registered twice with different types, or malformed."""


class BagTimeError(BagError, ValueError):
    """A timestamp is negative, not an integer, or goes back in time."""


class BagClosedError(BagError, RuntimeError):
    """The writer or reader was used after it was closed."""


class BagMetadataError(BagError):
    """metadata.yaml is missing, unreadable, of an unsupported version, or malformed."""


class BagMissingFileError(BagMetadataError, FileNotFoundError):
    """A file the bag needs (metadata.yaml or a storage file) does not exist."""


class BagCorruptError(BagError):
    """A storage file is not a valid MCAP file (bad magic, bad record, CRC mismatch)."""


class BagTruncatedError(BagCorruptError):
    """A storage file ends early (the writer was killed): it has no summary or footer.

    What it holds up to the first broken record can be read with
    ``BagReader(path, recover=True)`` or made whole with :func:`fg_nodes.bag.reindex`.
    """


class BagMismatchError(BagError):
    """metadata.yaml and the MCAP storage file disagree (topics, types or counts)."""
