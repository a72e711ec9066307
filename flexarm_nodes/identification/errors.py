"""Errors of the identification core (builtin bases via flexarm's hierarchy)."""
from __future__ import annotations

from flexarm_nodes.errors import ConfigError


class IdentificationError(ConfigError):
    """Identification input (data, settings, a model file) is invalid; one line naming the
    value and the accepted range."""
