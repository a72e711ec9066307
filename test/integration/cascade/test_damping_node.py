"""vibration_damping over DDS: runtime gain changes validated with reasons; NaN strain is
ignored and counted, a finite ξ stamped t_k answers each valid strain(t_k). The strain
feedback's gain schedule needs the configuration, so the test gives the node one
joint_states sample first (a scheduled law answers ξ = 0 until it knows q)."""
from __future__ import annotations

import math

import pytest

from flexarm_msgs_py import convert as cv

pytestmark = pytest.mark.ros


def test_gain_changes_validated_and_nan_strain_ignored(procs, probe, extra):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    procs.start_node('vd', 'vibration_damping', params={
        'robot': 'tudora3', 'law': 'strain_feedback', 'status_period': 0.1,
        'strain_gains': [0.001, 0.0, 0.0, 0.0, 0.0, -0.002]})
    cli = probe.node.create_client(SetParameters, '/flexarm/vibration_damping/set_parameters')
    assert probe.spin_until(cli.service_is_ready, 60)

    def set_param(name, value):
        if isinstance(value, list):
            pv = ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=value)
        elif isinstance(value, str):
            pv = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=value)
        else:
            pv = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value)
        fut = cli.call_async(SetParameters.Request(parameters=[Parameter(name=name, value=pv)]))
        assert probe.spin_until(fut.done, 30)
        return fut.result().results[0]

    r = set_param('strain_gains', [0.001, 0.002])
    assert not r.successful and '3x2' in r.reason
    r = set_param('strain_gains', [0.001, math.inf, 0.0, 0.0, 0.0, 0.0])
    assert not r.successful and 'finite' in r.reason
    r = set_param('law', 'lqr_hybrid')
    assert not r.successful and 'PZT' in r.reason
    r = set_param('highpass_hz', -1.0)
    assert not r.successful and 'out of range' in r.reason
    assert set_param('strain_gains', [0.002, 0.0, 0.0, 0.0, 0.0, -0.002]).successful

    extra.listen('damping_velocity')
    strain = extra.publisher('strain')
    joints = extra.publisher('joint_states')
    names = ('gauge1', 'gauge2')
    assert probe.spin_until(lambda: strain.get_subscription_count() > 0
                            and joints.get_subscription_count() > 0, 30)
    joints.publish(cv.make_joint_state(('joint1', 'joint2', 'joint3'), 0,
                                       position=[0.0, 0.0, 0.0]))

    def answered(stamp):
        return any(cv.stamp_to_ns(m.header.stamp) == stamp for m in probe.msgs['damping_velocity'])
    # sample 0 (re)sent until the node answers it: its reader has matched this new writer
    # (a first burst could otherwise be lost while it matches)
    for _ in range(30):
        strain.publish(cv.make_joint_state(names, 0, position=[10.0, 1.0]))
        if probe.spin_until(lambda: answered(0), 1.0):
            break
    for k in range(1, 40):
        value = [math.nan, 1.0] if k % 2 else [10.0 + k, 1.0]
        strain.publish(cv.make_joint_state(names, k * 2_000_000, position=value))
    assert probe.spin_until(lambda: len(probe.msgs['damping_velocity']) >= 20, 30)

    def st():
        for m in reversed(probe.msgs['status']):
            for e in cv.read_status(m):
                if e.name == 'vibration_damping':
                    return e.values
        return {}
    assert probe.spin_until(lambda: int(st().get('strain_ignored_nonfinite', 0)) == 20, 30)
    out = probe.msgs['damping_velocity']
    assert sorted({cv.stamp_to_ns(m.header.stamp) for m in out}) == \
        [k * 2_000_000 for k in range(0, 40, 2)]
    assert all(math.isfinite(v) for m in out for v in m.velocity)
    assert any(m.velocity[0] != 0.0 for m in out)
