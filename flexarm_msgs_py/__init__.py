"""flexarm wire contract: topic names, message types, QoS profiles, units and converters.

Everything that crosses the ROS graph is named here and only here (docs/architecture.md, Wire
contract). Importing this package does not import rclpy; the QoS helpers and converters import
the ROS message modules lazily, so the ROS-free core can use the value types and names without a
ROS install.
"""
from flexarm_msgs_py.errors import (
    ContractError,
    LengthMismatchError,
    MalformedMessageError,
    NonFiniteError,
    UnknownJointError,
    UnknownTopicError,
)
from flexarm_msgs_py.topics import TOPICS, TopicSpec, topic

__all__ = [
    'TOPICS', 'TopicSpec', 'topic',
    'ContractError', 'LengthMismatchError', 'MalformedMessageError', 'NonFiniteError',
    'UnknownJointError', 'UnknownTopicError',
]
