"""plant_sim in its own process over real DDS: streams, stamps, lockstep, watchdog, errors."""
from __future__ import annotations

import math
import subprocess
import time

import numpy as np
import pytest

from flexarm_msgs_py import convert as cv
from flexarm_msgs_py.qos import topic_qos
from flexarm_msgs_py.topics import topic
from flexarm_nodes.paths import shipped_robots

pytestmark = [pytest.mark.ros,
              pytest.mark.skipif('piezo_link' not in shipped_robots(),
                                 reason='piezo_link robot not shipped yet')]

ROBOT = 'piezo_link'
PERIOD_NS = 2_000_000  # 500 Hz


def stamps(msgs) -> list[int]:
    return [cv.stamp_to_ns(m.header.stamp) for m in msgs]


def clock_ns(msgs) -> list[int]:
    return [cv.stamp_to_ns(m.clock) for m in msgs]


def status_values(probe) -> dict[str, str]:
    if not probe.msgs['status']:
        return {}
    return cv.read_status(probe.msgs['status'][-1])[0].values


def start_plant(procs, **params):
    base = {'robot': ROBOT, 'marker_rate': 30.0, 'status_period': 0.1,
            'wait_for_subscribers': 1}
    return procs.start_node('plant_sim', 'plant_sim', params={**base, **params})


def joint_names():
    from flexarm_nodes.models.registry import build_plant

    return build_plant(ROBOT).joint_names


def test_lockstep_steps_only_when_commands_stamped_t_k_arrive(procs, probe):
    start_plant(procs, clock_mode='lockstep', lockstep_resend=0.2)
    names = joint_names()
    answering = {'on': True}

    def controller(msg):
        if answering['on']:
            probe.pub['motor_effort'].publish(cv.make_joint_state(
                names, cv.stamp_to_ns(msg.header.stamp), effort=[0.05] * len(names)))

    probe.on('joint_states', controller)
    assert probe.spin_until(lambda: len(set(stamps(probe.msgs['joint_states']))) > 200, 20)
    answering['on'] = False
    last = max(stamps(probe.msgs['joint_states']))
    probe.spin_for(0.7)  # no answers: the plant must hold t_k and resend it
    got = sorted(set(stamps(probe.msgs['joint_states'])))
    assert got[-1] <= last + PERIOD_NS  # at most the step answered before we stopped
    assert got == [got[0] + k * PERIOD_NS for k in range(len(got))]  # every sample, no gaps
    assert got[0] == 0
    assert int(status_values(probe).get('lockstep_resends', '0')) >= 1
    assert set(clock_ns(probe.msgs['clock'])) >= set(got)  # /clock carries every t_k
    strain = probe.msgs['strain']
    assert set(stamps(strain)) == set(got)
    assert all(len(m.position) == len(m.name) == 1 for m in strain)
    efforts = [m.effort[0] for m in probe.msgs['joint_states']
               if cv.stamp_to_ns(m.header.stamp) > PERIOD_NS]
    assert efforts and all(e == pytest.approx(0.05) for e in efforts)
    assert probe.msgs['joint_states'][-1].position[0] > 0  # the torque turned the hub


def test_freerun_publishes_every_sample_in_order_and_stops_after(procs, probe):
    child = start_plant(procs, clock_mode='freerun', stop_after=3.0, command_timeout=0.0)
    assert probe.spin_until(lambda: child.proc.poll() is not None, 30)
    probe.spin_for(0.2)
    assert child.proc.returncode == 0
    js = stamps(probe.msgs['joint_states'])
    assert len(js) > 100
    # sim-time grid of 500 Hz, in order; a consumer slower than freerun may miss samples
    # (KEEP_LAST history), which is why lossless runs use lockstep
    assert all(t % PERIOD_NS == 0 for t in js)
    assert all(b > a for a, b in zip(js, js[1:]))
    st = stamps(probe.msgs['strain'])
    assert st and all(t % PERIOD_NS == 0 for t in st) and set(st) & set(js)
    clk = clock_ns(probe.msgs['clock'])
    assert all(b > a for a, b in zip(clk, clk[1:]))
    values = status_values(probe)
    assert float(values['real_time_factor']) > 0 and values['clock_mode'] == 'freerun'
    last = probe.msgs['joint_states'][-1]
    assert list(last.name) == list(joint_names()) and len(last.effort) == len(last.name)


def test_stale_torque_brakes_the_arm_to_rest(procs, probe):
    start_plant(procs, clock_mode='freerun', command_timeout=0.1)
    names = joint_names()
    pushing = {'on': True}

    def controller(msg):
        if pushing['on']:
            probe.pub['motor_effort'].publish(cv.make_joint_state(
                names, cv.stamp_to_ns(msg.header.stamp), effort=[0.3] * len(names)))
            if msg.velocity[0] > 1.0:
                pushing['on'] = False

    probe.on('joint_states', controller)
    assert probe.spin_until(lambda: not pushing['on'], 20)
    n0 = len(probe.msgs['joint_states'])

    def at_rest():
        tail = probe.msgs['joint_states'][n0:][-250:]  # the last 0.5 s of sim time
        return len(tail) == 250 and max(abs(m.velocity[0]) for m in tail) < 0.02

    assert probe.spin_until(at_rest, 20)
    assert probe.spin_until(lambda: status_values(probe).get('stale') == 'true', 5)
    assert int(status_values(probe)['stale_events']) >= 1
    brake = [abs(m.effort[0]) for m in probe.msgs['joint_states'][n0:]]
    assert max(brake) > 0  # the brake torque acted, reported as applied effort


@pytest.mark.parametrize('gated', [True, False])
def test_freerun_is_paced_by_a_present_torque_loop(procs, probe, gated):
    """freerun with a torque loop answering every sample: the command gate holds sim time for
    each answer, so the torque applied at sample k is the answer to k − 1 or k − 2
    (max_command_lag 1); an ungated plant runs on, applying ever older answers."""
    start_plant(procs, clock_mode='freerun', command_timeout=0.5, gate_commands=gated)
    names = joint_names()
    unit = 1e-5                # N·m per sample index: the answer says which sample it answers
    lags: list[int] = []

    def controller(msg):
        k = cv.stamp_to_ns(msg.header.stamp) // PERIOD_NS
        if msg.effort[0] > 0:
            lags.append(k - round(msg.effort[0] / unit))
        if len(lags) < 300:
            probe.pub['motor_effort'].publish(cv.make_joint_state(
                names, cv.stamp_to_ns(msg.header.stamp), effort=[unit * k] * len(names)))

    probe.on('joint_states', controller)
    assert probe.spin_until(lambda: len(lags) >= 300, 60)
    lag = max(lags[50:])       # after the first answers matched the plant's reader
    print(f'gated={gated}: sample k applied the answer to k − {lag} at most')
    if gated:
        assert lag <= 2
    else:
        assert lag > 2


def test_nan_and_malformed_torques_never_reach_the_model(procs, probe):
    start_plant(procs, clock_mode='freerun', command_timeout=0.0)
    names = list(joint_names())
    assert probe.spin_until(lambda: len(probe.msgs['joint_states']) > 10, 20)
    bad = [[math.nan], [math.inf], [-math.inf], [1.0, 2.0]]
    for effort in bad:
        probe.pub['motor_effort'].publish(cv.make_joint_state([], 0, effort=effort))
    probe.pub['motor_effort'].publish(cv.make_joint_state(['nope'], 0, effort=[1.0]))
    probe.pub['motor_effort'].publish(cv.joint_state_bytes(names, 0, effort=[1.0])[:-5])
    assert probe.spin_until(
        lambda: int(status_values(probe).get('dropped_commands', '0')) >= 6, 10)
    probe.pub['motor_effort'].publish(cv.make_joint_state(names, 0, effort=[0.02]))
    assert probe.spin_until(lambda: probe.msgs['joint_states'][-1].effort[0] == 0.02, 10)
    for m in probe.msgs['joint_states']:
        assert np.all(np.isfinite(m.position)) and np.all(np.isfinite(m.effort))
        assert np.all(np.isfinite(m.velocity))
    assert any('dropped' in cv.read_status(s)[0].message for s in probe.msgs['status'])


@pytest.mark.parametrize('params, field', [
    ({'sensor_rate': 0.0}, 'sensor_rate'),
    ({'clock_mode': 'fast'}, 'clock_mode'),
    ({'initial_q': [0.1, 0.2, 0.3]}, 'initial_q'),
    ({'robot': 'no_such_robot'}, 'no_such_robot'),
])
def test_bad_parameter_exits_2_with_a_one_line_reason(procs, params, field):
    child = procs.start_node('plant_sim', 'plant_sim', params={'robot': ROBOT, **params})
    assert child.proc.wait(timeout=60) == 2
    lines = [ln for ln in procs.log_text('plant_sim').splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith('plant_sim: ') and field in lines[0]


def test_malformed_robot_file_exits_2_naming_the_field(procs, tmp_path):
    import yaml

    from flexarm_nodes.paths import robot_file

    data = yaml.safe_load(robot_file(ROBOT).read_text())
    data['link']['length'] = -0.65
    bad = tmp_path / 'bad_link.yaml'
    bad.write_text(yaml.safe_dump(data))
    child = procs.start_node('plant_sim', 'plant_sim', params={'robot': str(bad)})
    assert child.proc.wait(timeout=60) == 2
    lines = [ln for ln in procs.log_text('plant_sim').splitlines() if ln.strip()]
    assert len(lines) == 1 and 'bad_link.yaml' in lines[0] and 'link.length' in lines[0]


def test_plant_process_runs_with_localhost_discovery_and_latches_the_urdf(procs, probe):
    import xml.etree.ElementTree as ET

    child = start_plant(procs, clock_mode='freerun')
    assert probe.spin_until(lambda: len(probe.msgs['joint_states']) > 0, 20)
    assert probe.spin_until(lambda: len(probe.msgs['robot_description']) > 0, 10)
    urdf = ET.fromstring(probe.msgs['robot_description'][0].data)
    assert {j.get('name') for j in urdf.iter('joint')} >= set(joint_names())
    assert probe.spin_until(lambda: len(probe.msgs['arm_markers']) > 2, 10)
    assert len(probe.msgs['arm_markers'][-1].markers[0].points) >= 2
    with open(f'/proc/{child.proc.pid}/environ', 'rb') as fh:
        env = dict(kv.split(b'=', 1) for kv in fh.read().split(b'\0') if b'=' in kv)
    assert env[b'ROS_AUTOMATIC_DISCOVERY_RANGE'] == b'LOCALHOST'
    assert child.proc.poll() is None
    with pytest.raises(subprocess.TimeoutExpired):
        child.proc.wait(timeout=0.01)


def test_lockstep_timeout_proceeds_with_held_commands_and_counts_misses(procs, probe):
    start_plant(procs, clock_mode='lockstep', lockstep_timeout=0.05, lockstep_resend=0.0)
    assert probe.spin_until(
        lambda: int(status_values(probe).get('lockstep_misses', '0')) >= 3
        and len(set(stamps(probe.msgs['joint_states']))) >= 2, 20)
    got = sorted(set(stamps(probe.msgs['joint_states'])))
    assert len(got) >= 2 and all(t % PERIOD_NS == 0 for t in got)
    assert any('lockstep miss' in cv.read_status(s)[0].message for s in probe.msgs['status'])


def test_realtime_stamps_are_wall_clock_based_on_the_sample_grid(procs, probe):
    start_plant(procs, clock_mode='realtime')
    assert probe.spin_until(lambda: len(probe.msgs['joint_states']) > 100, 20)
    js = stamps(probe.msgs['joint_states'])
    assert all(b > a and (b - a) % PERIOD_NS == 0 for a, b in zip(js, js[1:]))
    assert abs(js[-1] * 1e-9 - time.time()) < 5.0  # system-clock stamps, not sim time
    assert not probe.msgs['clock']  # realtime: no /clock


def test_realtime_counts_samples_left_without_an_answer_as_late(procs, probe):
    """Commands whose stamp answers no sample leave every sample unanswered: each counted
    cycle is late by definition, whatever the timing; the plant reports it on status."""
    names = joint_names()

    def answer_no_sample(msg):
        ns = cv.stamp_to_ns(msg.header.stamp) + 1
        probe.pub['motor_effort'].publish(cv.make_joint_state(names, ns,
                                                              effort=np.zeros(len(names))))
    probe.on('joint_states', answer_no_sample)
    start_plant(procs, clock_mode='realtime')
    assert probe.spin_until(
        lambda: int(status_values(probe).get('motor_effort_cycles', '0')) >= 50, 30)
    v = status_values(probe)
    assert v['motor_effort_late'] == v['motor_effort_cycles']
    assert float(v['motor_effort_late_pct']) == 100.0
    assert v['pzt_voltage_cycles'] == '0'          # no pzt_voltage stream: not counted


def test_wait_for_commands_holds_t0_until_every_command_topic_has_a_publisher(procs,
                                                                            ros_context):
    """In its own namespace (the shared probe publishes commands from the start): the plant
    names what it waits for on status and samples nothing after t = 0 until motor_effort and
    then pzt_voltage (piezo_link has a PZT) each have a publisher."""
    import rclpy
    from rclpy.experimental import EventsExecutor

    ns = '/held'
    node = rclpy.create_node('held_probe', namespace=ns, context=ros_context)
    got = {'status': [], 'joint_states': []}
    for key in got:
        spec = topic(key)
        node.create_subscription(spec.msg_class(), spec.name,
                                 lambda m, key=key: got[key].append(m), topic_qos(key))
    ex = EventsExecutor(context=ros_context)
    ex.add_node(node)

    def spin_until(cond, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not cond():
            ex.spin_once(timeout_sec=0.02)
        return cond()

    def waiting_for():
        if not got['status']:
            return None
        return cv.read_status(got['status'][-1])[0].values.get('waiting_for', '')
    try:
        procs.start_node('plant_sim', 'plant_sim', namespace=ns, params={
            'robot': ROBOT, 'clock_mode': 'realtime', 'status_period': 0.05,
            'wait_for_commands': True})
        assert spin_until(lambda: waiting_for() == 'a publisher of motor_effort, a publisher '
                          'of pzt_voltage', 30), waiting_for()
        entry = cv.read_status(got['status'][-1])[0]
        assert 'holding t = 0' in entry.message
        pubs = [node.create_publisher(topic('motor_effort').msg_class(),
                                      topic('motor_effort').name, topic_qos('motor_effort'))]
        assert spin_until(lambda: waiting_for() == 'a publisher of pzt_voltage', 30), \
            waiting_for()
        assert len(set(stamps(got['joint_states']))) <= 1     # held at the t = 0 sample
        pubs.append(node.create_publisher(topic('pzt_voltage').msg_class(),
                                          topic('pzt_voltage').name, topic_qos('pzt_voltage')))
        assert spin_until(lambda: len(got['joint_states']) > 10, 30)
        assert spin_until(lambda: waiting_for() == '', 30)      # (then braking: no torque)
    finally:
        ex.shutdown()
        node.destroy_node()


def test_plant_owns_sim_time_and_never_subscribes_to_clock(procs, probe):
    start_plant(procs, clock_mode='freerun', use_sim_time=True)
    assert probe.spin_until(lambda: len(probe.msgs['clock']) > 10, 20)
    node = probe.node

    def graph_known():  # endpoint node names arrive after the endpoints themselves
        eps = node.get_publishers_info_by_topic('/clock') + \
            node.get_subscriptions_info_by_topic('/clock')
        return any(e.node_name == 'plant_sim' for e in eps) and all(
            not e.node_name.startswith('_NODE_NAME_UNKNOWN') for e in eps)

    assert probe.spin_until(graph_known, 20)
    subs = node.get_subscriptions_info_by_topic('/clock')
    assert [s.node_name for s in subs if s.node_name == 'plant_sim'] == []
    assert [s.node_name for s in subs] == ['probe']
    assert 'use_sim_time ignored' in procs.log_text('plant_sim')


def test_lockstep_runs_are_deterministic(procs, probe):
    names = joint_names()

    def run():
        probe.msgs.clear()
        probe.hooks.clear()
        child = start_plant(procs, clock_mode='lockstep', seed=7, stop_after=0.3,
                            initial_elastic=[0.001, 0.0, 0.0])

        def controller(msg):  # feedback on the measurement: any reordering would show
            probe.pub['motor_effort'].publish(cv.make_joint_state(
                names, cv.stamp_to_ns(msg.header.stamp),
                effort=[-0.2 * msg.velocity[0] + 0.01] * len(names)))

        probe.on('joint_states', controller)
        assert probe.spin_until(lambda: child.proc.poll() is not None, 30)
        by_stamp = {}
        for m in probe.msgs['strain']:
            by_stamp[cv.stamp_to_ns(m.header.stamp)] = tuple(m.position)
        for m in probe.msgs['joint_states']:
            by_stamp[('q', cv.stamp_to_ns(m.header.stamp))] = tuple(m.position)
        procs.stop()
        return by_stamp

    a, b = run(), run()
    assert len(a) > 250 and a == b


def test_parameters_are_described_and_runtime_changes_validated(procs, probe):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import DescribeParameters, SetParameters

    start_plant(procs, clock_mode='freerun', wait_for_subscribers=0)
    node = probe.node
    describe = node.create_client(DescribeParameters, '/flexarm/plant_sim/describe_parameters')
    setp = node.create_client(SetParameters, '/flexarm/plant_sim/set_parameters')
    assert probe.spin_until(lambda: describe.service_is_ready() and setp.service_is_ready(), 30)

    def call(client, request):
        future = client.call_async(request)
        assert probe.spin_until(future.done, 10)
        return future.result()

    desc = call(describe, DescribeParameters.Request(names=['sensor_rate', 'stale_behavior']))
    rate, stale = desc.descriptors
    assert '[Hz]' in rate.description and '[1, 10000]' in rate.description and rate.read_only
    assert 'brake, zero_torque' in stale.description

    def set_double(name, value):
        v = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value)
        return call(setp, SetParameters.Request(parameters=[Parameter(name=name, value=v)]))

    assert set_double('marker_exaggeration', 50.0).results[0].successful
    bad = set_double('marker_exaggeration', -1.0).results[0]
    assert not bad.successful and 'out of range [0, 1000]' in bad.reason
    ro = set_double('sensor_rate', 100.0).results[0]
    assert not ro.successful


def test_freerun_max_rtf_caps_the_speed(procs, probe):
    child = start_plant(procs, clock_mode='freerun', max_rtf=4.0, stop_after=6.0)
    assert probe.spin_until(lambda: child.proc.poll() is not None, 60)
    assert child.proc.returncode == 0
    rtfs = [float(cv.read_status(m)[0].values['real_time_factor'])
            for m in probe.msgs['status']]
    finite = [r for r in rtfs if math.isfinite(r)]
    assert finite and max(finite) <= 4.4  # never faster than the cap (+ window jitter)
