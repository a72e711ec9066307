"""rosbag2 (Jazzy, metadata version 9) MCAP bags, ROS-free: the CDR bytes are opaque here.

- :mod:`.interfaces`: value types (QosProfile, TopicInfo, BagMessage).
- :mod:`.msgdefs`: ros2msg schema text and RIHS01 type hashes from the installed share folders.
- :mod:`.metadata`: ``metadata.yaml`` and the ``rosbag2`` MCAP metadata record.
- :mod:`.writer`: :class:`BagWriter` (splitting, never overwrites).
- :mod:`.reader`: :class:`BagReader`, :func:`bag_info`.
- :mod:`.recover`: rebuild a finalised bag after a crash.
"""
from flexarm_nodes.bag.errors import (
    BagCorruptError,
    BagError,
    BagExistsError,
    BagFormatError,
    BagStateError,
    MessageDefinitionError,
)
from flexarm_nodes.bag.interfaces import BagMessage, QosProfile, TopicInfo

__all__ = ['BagCorruptError', 'BagError', 'BagExistsError', 'BagFormatError', 'BagMessage',
           'BagStateError', 'MessageDefinitionError', 'QosProfile', 'TopicInfo']
