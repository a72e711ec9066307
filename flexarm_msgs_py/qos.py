"""QoS profiles for the contract's QoS classes (see :mod:`flexarm_msgs_py.topics`)."""
from __future__ import annotations

from flexarm_msgs_py.topics import topic

STREAM_DEPTH = 1000  # 2 s at 500 Hz: a subscriber starved for a moment (e.g. the
# recorder on a loaded machine) still gets every sample from the reliable history


def qos_profile(qos_class: str):
    """rclpy QoSProfile for a QoS class key."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    rel, best = ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT
    vol, latched = DurabilityPolicy.VOLATILE, DurabilityPolicy.TRANSIENT_LOCAL
    table = {
        'stream': (rel, STREAM_DEPTH, vol),
        'event': (rel, 10, vol),
        'latched': (rel, 1, latched),
        'status': (rel, 50, vol),
        'diagnostics': (rel, 1, vol),     # diagnostic_updater's create_publisher(…, 1)
        'view': (best, 5, vol),
        'clock': (rel, STREAM_DEPTH, vol),
        'tf': (rel, 100, vol),
        'tf_static': (rel, 1, latched),
    }
    if qos_class not in table:
        raise ValueError(f'unknown QoS class {qos_class!r}; known: {", ".join(table)}')
    reliability, depth, durability = table[qos_class]
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=reliability, durability=durability)


def topic_qos(key: str):
    """QoSProfile of a contract topic."""
    return qos_profile(topic(key).qos)
