"""Errors of the estimation core (builtin bases via the flexarm hierarchy)."""
from flexarm_nodes.errors import ConfigError, ModelError


class EstimationError(ModelError):
    """A model for estimation cannot be built (e.g. no observable elastic mode)."""


class EstimatorConfigError(ConfigError):
    """An estimator setting is invalid; the message names it and the accepted range."""
