"""Converters between numpy / value types and the standard ROS messages of the contract.

Readers validate: wrong lengths raise LengthMismatchError, unknown names UnknownJointError,
NaN/Inf NonFiniteError; each message names the offending value and the accepted range.
Message modules are imported lazily so the core can import this module without ROS.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from flexarm_msgs_py.cdr import encode_joint_state, encode_tf_message
from flexarm_msgs_py.errors import LengthMismatchError, NonFiniteError, UnknownJointError
from flexarm_msgs_py.values import FrameTransform, Level, StatusEntry, Trajectory, Wrench

NS_PER_S = 1_000_000_000


# ---------------------------------------------------------------- time
def ns_to_stamp(ns: int):
    """builtin_interfaces/Time from integer nanoseconds."""
    from builtin_interfaces.msg import Time

    ns = int(ns)
    return Time(sec=ns // NS_PER_S, nanosec=ns % NS_PER_S)


def stamp_to_ns(stamp) -> int:
    """Integer nanoseconds from a builtin_interfaces/Time."""
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def seconds_to_ns(t: float) -> int:
    """Round seconds to integer nanoseconds."""
    return int(round(float(t) * NS_PER_S))


# ---------------------------------------------------------------- vectors
def check_vector(values: Sequence[float] | np.ndarray, n: int | None, what: str,
                 *, finite: bool = True) -> np.ndarray:
    """Validate a vector: length n (if given) and finiteness. Returns float64 array."""
    arr = np.asarray(values, dtype=float).reshape(-1)
    if n is not None and arr.size != n:
        raise LengthMismatchError(f'{what}: expected {n} values, got {arr.size}')
    if finite and not np.isfinite(arr).all():
        bad = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise NonFiniteError(f'{what}[{bad}] = {arr[bad]} is not finite')
    return arr


def order_by_names(names: Sequence[str], values: Sequence[float], expected: Sequence[str],
                   what: str, *, finite: bool = True) -> np.ndarray:
    """Reorder `values` given under `names` into the order of `expected`.

    Empty `names` means the values are already in `expected` order. Every expected name must be
    present exactly once; unknown names are rejected.
    """
    expected = tuple(expected)
    if len(names) == 0:
        return check_vector(values, len(expected), what, finite=finite)
    if len(names) != len(values):
        raise LengthMismatchError(
            f'{what}: {len(names)} names but {len(values)} values')
    if tuple(names) == expected:      # the usual case: already in order
        return check_vector(values, len(expected), what, finite=finite)
    index = {name: i for i, name in enumerate(expected)}
    out = np.full(len(expected), np.nan)
    seen = set()
    for name, value in zip(names, values):
        if name not in index:
            raise UnknownJointError(
                f'{what}: unknown name {name!r}; expected one of {", ".join(expected)}')
        if name in seen:
            raise UnknownJointError(f'{what}: name {name!r} given twice')
        seen.add(name)
        out[index[name]] = value
    missing = [n for n in expected if n not in seen]
    if missing:
        raise LengthMismatchError(f'{what}: missing {", ".join(missing)}')
    return check_vector(out, len(expected), what, finite=finite)


# ---------------------------------------------------------------- JointState
def make_joint_state(names: Sequence[str], stamp_ns: int, position=None, velocity=None,
                     effort=None, frame_id: str = ''):
    """sensor_msgs/JointState with the given fields (None → empty)."""
    from sensor_msgs.msg import JointState

    msg = JointState()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.header.frame_id = frame_id
    msg.name = list(names)
    if position is not None:
        msg.position = np.asarray(position, dtype=float).tolist()
    if velocity is not None:
        msg.velocity = np.asarray(velocity, dtype=float).tolist()
    if effort is not None:
        msg.effort = np.asarray(effort, dtype=float).tolist()
    return msg


def joint_state_bytes(names: Sequence[str], stamp_ns: int, position=None, velocity=None,
                      effort=None, frame_id: str = '') -> bytes:
    """The JointState `make_joint_state` builds, serialized (CDR) for `Publisher.publish`:
    high-rate publishers skip rclpy's message object and its field-by-field conversion."""
    return encode_joint_state(tuple(names), stamp_ns, position, velocity, effort, frame_id)


def read_joint_field(msg, field: str, expected: Sequence[str], *, what: str | None = None,
                     finite: bool = True) -> np.ndarray:
    """One field ('position', 'velocity', 'effort') of a JointState in `expected` order.
    `msg` is a message object or a :class:`flexarm_msgs_py.cdr.JointStateView`."""
    return order_by_names(msg.name, getattr(msg, field), expected,
                          what or f'JointState.{field}', finite=finite)


# ---------------------------------------------------------------- estimate
def _estimate_fields(mode_names, dist_names, modal_position, modal_velocity, disturbance):
    nm, nd = len(mode_names), len(dist_names)
    pos = np.concatenate([check_vector(modal_position, nm, 'modal_position'), np.zeros(nd)])
    vel = np.concatenate([check_vector(modal_velocity, nm, 'modal_velocity'), np.zeros(nd)])
    eff = np.concatenate([np.zeros(nm), check_vector(disturbance, nd, 'disturbance')])
    return tuple(mode_names) + tuple(dist_names), pos, vel, eff


def make_estimate(stamp_ns: int, mode_names: Sequence[str], dist_names: Sequence[str],
                  modal_position, modal_velocity, disturbance):
    """`estimate` JointState: modes then disturbances (docs/architecture.md, Wire contract)."""
    names, pos, vel, eff = _estimate_fields(mode_names, dist_names, modal_position,
                                            modal_velocity, disturbance)
    return make_joint_state(names, stamp_ns, pos, vel, eff)


def estimate_bytes(stamp_ns: int, mode_names: Sequence[str], dist_names: Sequence[str],
                   modal_position, modal_velocity, disturbance) -> bytes:
    """`make_estimate`, serialized (CDR) for `Publisher.publish`."""
    names, pos, vel, eff = _estimate_fields(mode_names, dist_names, modal_position,
                                            modal_velocity, disturbance)
    return encode_joint_state(names, stamp_ns, pos, vel, eff)


def read_estimate(msg, mode_names: Sequence[str], dist_names: Sequence[str]):
    """(modal_position, modal_velocity, disturbance) from an `estimate` JointState."""
    names = tuple(mode_names) + tuple(dist_names)
    pos = read_joint_field(msg, 'position', names, what='estimate.position')
    vel = read_joint_field(msg, 'velocity', names, what='estimate.velocity')
    eff = read_joint_field(msg, 'effort', names, what='estimate.effort')
    nm = len(mode_names)
    return pos[:nm], vel[:nm], eff[nm:]


# ---------------------------------------------------------------- Imu
def make_imu(stamp_ns: int, frame_id: str, linear_acceleration, accel_variance: float = 0.0):
    """sensor_msgs/Imu carrying only linear acceleration (orientation unknown)."""
    from sensor_msgs.msg import Imu

    msg = Imu()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.header.frame_id = frame_id
    a = check_vector(linear_acceleration, 3, 'linear_acceleration', finite=False)
    msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z = (
        float(a[0]), float(a[1]), float(a[2]))
    msg.orientation_covariance[0] = -1.0
    msg.angular_velocity_covariance[0] = -1.0
    msg.linear_acceleration_covariance = [float(accel_variance), 0.0, 0.0, 0.0,
                                          float(accel_variance), 0.0, 0.0, 0.0,
                                          float(accel_variance)]
    return msg


def read_imu_accel(msg) -> np.ndarray:
    """Linear acceleration [m/s²] of an Imu message; NaN/Inf rejected."""
    a = msg.linear_acceleration
    return check_vector([a.x, a.y, a.z], 3, 'Imu.linear_acceleration')


# ---------------------------------------------------------------- Float64MultiArray
def make_float64_array(values):
    """std_msgs/Float64MultiArray with data only."""
    from std_msgs.msg import Float64MultiArray

    msg = Float64MultiArray()
    msg.data = np.asarray(values, dtype=float).tolist()
    return msg


def read_float64_array(msg, n: int, what: str = 'Float64MultiArray.data') -> np.ndarray:
    """Data of a Float64MultiArray, length n, finite."""
    return check_vector(list(msg.data), n, what)


# ---------------------------------------------------------------- JointTrajectory
def make_joint_trajectory(traj: Trajectory, stamp_ns: int = 0, frame_id: str = ''):
    """trajectory_msgs/JointTrajectory from a Trajectory."""
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    msg = JointTrajectory()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.header.frame_id = frame_id
    msg.joint_names = list(traj.joint_names)
    for k, t in enumerate(np.asarray(traj.times, dtype=float)):
        pt = JointTrajectoryPoint()
        pt.positions = np.asarray(traj.positions[k], dtype=float).tolist()
        if traj.velocities is not None:
            pt.velocities = np.asarray(traj.velocities[k], dtype=float).tolist()
        if traj.accelerations is not None:
            pt.accelerations = np.asarray(traj.accelerations[k], dtype=float).tolist()
        ns = seconds_to_ns(t)
        pt.time_from_start = Duration(sec=ns // NS_PER_S, nanosec=ns % NS_PER_S)
        msg.points.append(pt)
    return msg


def read_joint_trajectory(msg, expected: Sequence[str]) -> Trajectory:
    """Trajectory in `expected` joint order; rejects bad lengths, NaN, non-increasing times."""
    expected = tuple(expected)
    names = list(msg.joint_names)
    if not msg.points:
        raise LengthMismatchError('JointTrajectory: no points')
    times, pos, vel, acc = [], [], [], []
    has_vel = all(len(p.velocities) > 0 for p in msg.points)
    has_acc = all(len(p.accelerations) > 0 for p in msg.points)
    for k, p in enumerate(msg.points):
        t = p.time_from_start.sec + p.time_from_start.nanosec * 1e-9
        if times and t <= times[-1]:
            raise LengthMismatchError(
                f'JointTrajectory: time_from_start of point {k} ({t:.6g} s) is not after '
                f'point {k - 1} ({times[-1]:.6g} s); times must increase strictly')
        times.append(t)
        pos.append(order_by_names(names, list(p.positions), expected,
                                  f'JointTrajectory.points[{k}].positions'))
        if has_vel:
            vel.append(order_by_names(names, list(p.velocities), expected,
                                      f'JointTrajectory.points[{k}].velocities'))
        if has_acc:
            acc.append(order_by_names(names, list(p.accelerations), expected,
                                      f'JointTrajectory.points[{k}].accelerations'))
    return Trajectory(expected, np.array(times), np.array(pos),
                      np.array(vel) if has_vel else None, np.array(acc) if has_acc else None)


# ---------------------------------------------------------------- WrenchStamped
#: WrenchStamped frame ids that mean world-frame components (at the last link's tip).
WORLD_FRAMES = ('', 'world')


def make_wrench(w: Wrench):
    """geometry_msgs/WrenchStamped expressed in frame_id = w.frame or, for a world-frame
    wrench, w.link (components are then read in that link's frame, see `read_wrench`)."""
    from geometry_msgs.msg import WrenchStamped

    msg = WrenchStamped()
    msg.header.stamp = ns_to_stamp(w.stamp_ns)
    msg.header.frame_id = w.frame or w.link
    f = check_vector(w.force, 3, 'force')
    m = check_vector(w.torque, 3, 'torque')
    msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = map(float, f)
    msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z = map(float, m)
    return msg


def read_wrench(msg, links: Sequence[str] | None = None) -> Wrench:
    """Wrench from WrenchStamped, expressed in its header.frame_id (ROS convention).

    frame_id = a link name: force and torque in that link's frame, acting at its tip
    (Wrench.frame = link); 'world' or empty: world-frame components acting at the tip of the
    last of `links` (Wrench.frame = ''; needs `links`). The link must be one of `links` if
    given; values finite.
    """
    frame = msg.header.frame_id
    if frame in WORLD_FRAMES:
        if not links:
            raise UnknownJointError(f'WrenchStamped.header.frame_id = {frame!r} (world): no '
                                    'link to apply it to')
        link, frame = links[-1], ''
    else:
        link = frame
        if links is not None and link not in links:
            raise UnknownJointError(
                f'WrenchStamped.header.frame_id: unknown link {link!r}; expected world or one '
                f'of {", ".join(links)}')
    f, m = msg.wrench.force, msg.wrench.torque
    return Wrench(link, check_vector([f.x, f.y, f.z], 3, 'wrench.force'),
                  check_vector([m.x, m.y, m.z], 3, 'wrench.torque'),
                  stamp_to_ns(msg.header.stamp), frame)


# ---------------------------------------------------------------- DiagnosticArray
def make_status(stamp_ns: int, entries: Sequence[StatusEntry]):
    """diagnostic_msgs/DiagnosticArray from StatusEntry values."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

    msg = DiagnosticArray()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    for e in entries:
        st = DiagnosticStatus()
        st.level = bytes([int(e.level)])
        st.name = e.name
        st.message = e.message
        st.hardware_id = e.hardware_id
        st.values = [KeyValue(key=str(k), value=str(v)) for k, v in e.values.items()]
        msg.status.append(st)
    return msg


def read_status(msg) -> list[StatusEntry]:
    """StatusEntry values from a DiagnosticArray."""
    out = []
    for st in msg.status:
        level = st.level[0] if isinstance(st.level, (bytes, bytearray)) else int(st.level)
        out.append(StatusEntry(st.name, Level(level), st.message, st.hardware_id,
                               {kv.key: kv.value for kv in st.values}))
    return out


# ---------------------------------------------------------------- misc
def make_clock(ns: int):
    """rosgraph_msgs/Clock."""
    from rosgraph_msgs.msg import Clock

    return Clock(clock=ns_to_stamp(ns))


def make_string(text: str):
    """std_msgs/String."""
    from std_msgs.msg import String

    return String(data=text)


def make_arm_markers(stamp_ns: int, frame_id: str, polylines: Sequence[np.ndarray],
                     namespace: str = 'arm', width: float = 0.02):
    """visualization_msgs/MarkerArray: one LINE_STRIP per polyline ((k, 3) points [m])."""
    from geometry_msgs.msg import Point
    from visualization_msgs.msg import Marker, MarkerArray

    arr = MarkerArray()
    stamp = ns_to_stamp(stamp_ns)
    for i, line in enumerate(polylines):
        m = Marker()
        m.header.stamp = stamp
        m.header.frame_id = frame_id
        m.ns = namespace
        m.id = i
        m.type = Marker.LINE_STRIP
        m.action = Marker.ADD
        m.pose.orientation.w = 1.0
        m.scale.x = width
        m.color.r, m.color.g, m.color.b, m.color.a = 0.2, 0.5 + 0.4 * (i % 2), 0.9, 1.0
        m.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in line]
        arr.markers.append(m)
    return arr


# ---------------------------------------------------------------- tf
def make_tf_message(stamp_ns: int, transforms: Sequence[FrameTransform]):
    """tf2_msgs/TFMessage: one geometry_msgs/TransformStamped per transform, all stamped
    `stamp_ns` (header.frame_id = parent, child_frame_id = child)."""
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage

    stamp = ns_to_stamp(stamp_ns)
    out = []
    for f in transforms:
        m = TransformStamped()
        m.header.stamp = stamp
        m.header.frame_id = f.parent
        m.child_frame_id = f.child
        t, r = m.transform.translation, m.transform.rotation
        t.x, t.y, t.z = (float(v) for v in f.translation)
        r.x, r.y, r.z, r.w = (float(v) for v in f.rotation)
        out.append(m)
    return TFMessage(transforms=out)


def tf_message_bytes(stamp_ns: int, transforms: Sequence[FrameTransform]) -> bytes:
    """The TFMessage `make_tf_message` builds, serialized (CDR) for `Publisher.publish`."""
    pairs = tuple((f.parent, f.child) for f in transforms)
    values = [(*f.translation, *f.rotation) for f in transforms]
    return encode_tf_message(stamp_ns, pairs, values)


def read_tf_message(msg) -> list[tuple[int, FrameTransform]]:
    """(stamp [ns], FrameTransform) per transform of a tf2_msgs/TFMessage; a non-finite
    value raises NonFiniteError naming the frame."""
    out = []
    for m in msg.transforms:
        t, r = m.transform.translation, m.transform.rotation
        xyz = check_vector((t.x, t.y, t.z), 3, f'{m.child_frame_id} translation')
        quat = check_vector((r.x, r.y, r.z, r.w), 4, f'{m.child_frame_id} rotation')
        out.append((stamp_to_ns(m.header.stamp),
                    FrameTransform(m.header.frame_id, m.child_frame_id,
                                   (float(xyz[0]), float(xyz[1]), float(xyz[2])),
                                   (float(quat[0]), float(quat[1]), float(quat[2]),
                                    float(quat[3])))))
    return out


__all__ = [
    'Level', 'StatusEntry', 'Trajectory', 'Wrench',
    'ns_to_stamp', 'stamp_to_ns', 'seconds_to_ns', 'check_vector', 'order_by_names',
    'make_joint_state', 'read_joint_field', 'make_estimate', 'read_estimate', 'make_imu',
    'read_imu_accel', 'make_float64_array', 'read_float64_array', 'make_joint_trajectory',
    'read_joint_trajectory', 'make_wrench', 'read_wrench', 'make_status', 'read_status',
    'make_clock', 'make_string', 'make_arm_markers', 'FrameTransform', 'make_tf_message',
    'tf_message_bytes', 'read_tf_message',
]
