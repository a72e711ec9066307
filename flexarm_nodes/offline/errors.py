"""Errors of the offline package (builtin bases via the flexarm hierarchy)."""
from __future__ import annotations

from flexarm_nodes.errors import ConfigError


class ShaperError(ConfigError):
    """A shaper specification (frequency, damping ratio, tolerance, impulses) or its input
    (trajectory, modes document) is invalid; the message is one line naming the bad value and
    the accepted range."""
