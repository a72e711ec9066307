"""The flexarm error hierarchy (builtin bases, wrapped with context at layer boundaries)."""


class FlexarmError(Exception):
    """Base of every flexarm error."""


class ConfigError(FlexarmError, ValueError):
    """A robot, scenario or parameter file (or value) is invalid; the message names the field."""


class ModelError(FlexarmError, RuntimeError):
    """A model cannot be built or evaluated."""


class PlantDivergedError(ModelError):
    """A plant's integration left its bounds (a non-finite state or an energy beyond the
    plant's bound); the message names the plant, the time and the quantity. The plant keeps
    raising it until it is reset."""


class PlantInputError(FlexarmError, ValueError):
    """A plant was stepped with a non-finite or wrongly sized input (torque, voltage, wrench);
    the message names the input and the offending value. The plant state is left unchanged."""
