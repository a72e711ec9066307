"""The flexarm error hierarchy (builtin bases, wrapped with context at layer boundaries)."""


class FlexarmError(Exception):
    """Base of every flexarm error."""


class ConfigError(FlexarmError, ValueError):
    """A robot, scenario or parameter file (or value) is invalid; the message names the field."""


class ModelError(FlexarmError, RuntimeError):
    """A model cannot be built or evaluated."""
