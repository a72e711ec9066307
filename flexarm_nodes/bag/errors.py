"""Errors of the bag subpackage (one line each, naming the file and what is wrong)."""
from __future__ import annotations

from flexarm_nodes.errors import FlexarmError


class BagError(FlexarmError):
    """Base of every bag error; str(err) is a one-line reason fit for a CLI."""


class BagExistsError(BagError, FileExistsError):
    """The output bag path already exists (the writer never overwrites)."""


class BagFormatError(BagError, ValueError):
    """A path is not a flexarm/rosbag2 MCAP bag, or its metadata is malformed."""


class BagCorruptError(BagError, ValueError):
    """A bag file's contents fail validation (chunk CRC, truncated or garbled record)."""


class BagStateError(BagError, RuntimeError):
    """A writer method was called in the wrong state (closed, unknown topic)."""


class MessageDefinitionError(BagError, LookupError):
    """A message type's .msg definition cannot be found in the installed share folders."""
