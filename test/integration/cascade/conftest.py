"""Helpers for the cascade integration tests: a lockstep graph run to a sim time, and the
probe's recorded streams as arrays indexed by stamp."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_msgs_py import convert as cv
from flexarm_msgs_py.qos import topic_qos
from flexarm_msgs_py.topics import topic


def sim_time(probe, key: str = 'joint_states') -> float:
    msgs = probe.msgs[key]
    return cv.stamp_to_ns(msgs[-1].header.stamp) / 1e9 if msgs else -1.0


def series(msgs, field: str, index: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(t, value) of one field entry per unique stamp, in stamp order (resends dropped)."""
    by = {}
    for m in msgs:
        by[cv.stamp_to_ns(m.header.stamp)] = m
    keys = sorted(by)
    t = np.array(keys) / 1e9
    if field == 'accel':
        vals = [getattr(by[k].linear_acceleration, 'xyz'[index]) for k in keys]
    else:
        vals = [getattr(by[k], field)[index] for k in keys]
    return t, np.array(vals, dtype=float)


def run_until(probe, t_end: float, timeout: float = 60.0, key: str = 'joint_states') -> None:
    assert probe.spin_until(lambda: sim_time(probe, key) >= t_end - 1e-6, timeout), \
        f'lockstep graph stalled at t = {sim_time(probe, key):.3f} s (wanted {t_end} s)'


def reset(procs, probe) -> None:
    """Stop every node of the previous run and forget what the probe received."""
    procs.stop()
    procs.children.clear()
    for msgs in probe.msgs.values():
        msgs.clear()
    probe.hooks.clear()


class Extra:
    """Extra subscriptions/publishers on the probe node for topics it does not handle."""

    def __init__(self, probe) -> None:
        self.probe = probe
        self.pub = {}

    def listen(self, key: str) -> None:
        spec = topic(key)
        self.probe.node.create_subscription(spec.msg_class(), spec.name,
                                            self.probe._recorder(key), topic_qos(key))

    def publisher(self, key: str):
        if key not in self.pub:
            spec = topic(key)
            self.pub[key] = self.probe.node.create_publisher(spec.msg_class(), spec.name,
                                                             topic_qos(key))
        return self.pub[key]


@pytest.fixture
def extra(probe):
    return Extra(probe)


def wait_for_plant(probe, keys=('joint_states', 'strain'), timeout: float = 30.0) -> None:
    """Wait until the probe sees the plant's publishers, so (with the controllers started
    after this) it receives every sample from t_0: a lockstep plant holds t_0 until answered."""
    names = [probe.node.resolve_topic_name(topic(k).name) for k in keys]
    assert probe.spin_until(lambda: all(probe.node.count_publishers(n) > 0 for n in names),
                            timeout), f'plant publishers {names} not seen'
    drain(probe)


def drain(probe, wall: float = 0.3) -> None:
    """Receive whatever is still in flight (e.g. from a previous run's plant), then forget
    everything received; a waiting lockstep plant resends t_0, so nothing new is lost."""
    probe.spin_for(wall)
    for msgs in probe.msgs.values():
        msgs.clear()


def start_excited_fem_plant(procs, probe, sim_s: float, estimator: bool = True) -> None:
    """fem_link in lockstep for `sim_s`, driven by [DelayKF]'s two-tone hub torque (§5.4) that
    the probe publishes as motor_effort for every joint_states(t_k); the PZT comes from the
    nodes under test, started before this. With `estimator`, the plant starts only once the
    estimator's tip_accel subscription is in the graph: the lockstep plant does not wait for
    it, and a slow start-up under load would otherwise miss the whole run."""
    if estimator:
        name = probe.node.resolve_topic_name(topic('tip_accel').name)
        assert probe.spin_until(lambda: probe.node.count_subscribers(name) >= 2, 60), \
            'the estimator did not subscribe to tip_accel within 60 s'    # probe + estimator
    from flexarm_nodes.models.registry import build_plant
    from flexarm_studies.paper_runs import fem_excitation

    plant = build_plant('fem_link')
    exc, _ = fem_excitation(plant)
    names = plant.joint_names

    def motor(msg):
        ns = cv.stamp_to_ns(msg.header.stamp)
        probe.pub['motor_effort'].publish(cv.make_joint_state(names, ns,
                                                              effort=exc(ns / 1e9)))

    drain(probe)
    probe.on('joint_states', motor)
    procs.start_node('plant', 'plant_sim', params={
        'robot': 'fem_link', 'clock_mode': 'lockstep', 'marker_rate': 0.0,
        'lockstep_inputs': ['motor_effort', 'pzt_voltage'], 'stop_after': sim_s})
