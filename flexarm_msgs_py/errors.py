"""Errors raised when a message does not fit the contract. All subclass ValueError."""


class ContractError(ValueError):
    """A message or value violates the flexarm wire contract."""


class LengthMismatchError(ContractError):
    """A vector field has the wrong number of entries."""


class NonFiniteError(ContractError):
    """A field holds NaN or Inf where a finite number is required."""


class UnknownJointError(ContractError):
    """A name in a message is not one of the expected joint/channel names."""


class MalformedMessageError(ContractError):
    """Serialized bytes that are not a valid message of the expected type."""


class UnknownTopicError(ContractError, KeyError):
    """A topic key is not part of the contract."""
