"""Errors of the simulation core (on the flexarm bases)."""
from flexarm_nodes.errors import ConfigError, FlexarmError


class SimConfigError(ConfigError):
    """A simulation setting is invalid; the message names it and the accepted range."""


class SimError(FlexarmError, RuntimeError):
    """The simulation cannot continue (e.g. the model diverged)."""
