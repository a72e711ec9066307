"""`flexarm report` and `flexarm play` accept a bare .mcap (mcap-ros2-support's writer);
report times are the messages' header stamps, not their receive times."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_nodes.cli.main import main
from flexarm_nodes.runtime.launcher import node_argv

pytestmark = pytest.mark.ros
N = 200
STRETCH = 5  # receive (log) times run 5x slower than the stamps: a loaded machine


def _stamp(ns: int) -> dict:
    return {'sec': ns // 10**9, 'nanosec': ns % 10**9}


def write_bare(path, n: int = N):
    """joint_states (two joints, joint1 at rest) and strain, 2 ms apart in sim time."""
    from mcap_ros2.writer import Writer

    from flexarm_nodes.bag.msgdefs import message_definition

    with open(path, 'wb') as fh:
        w = Writer(fh)
        js = w.register_msgdef('sensor_msgs/msg/JointState',
                               message_definition('sensor_msgs/msg/JointState'))
        for k in range(n):
            stamp = k * 2_000_000
            log = 10**9 + STRETCH * stamp
            hdr = {'stamp': _stamp(stamp), 'frame_id': ''}
            w.write_message('/flexarm/joint_states', js, {
                'header': hdr, 'name': ['joint1', 'joint2'],
                'position': [1e-18 * (k % 3), 0.4 * min(k, 100) / 100],
                'velocity': [0.0, 0.2 if k < 100 else 0.0], 'effort': [0.0, 0.0]},
                log_time=log, publish_time=log, sequence=k)
            w.write_message('/flexarm/strain', js, {
                'header': hdr, 'name': ['gauge1'], 'position': [np.sin(k / 5.0)],
                'velocity': [], 'effort': []}, log_time=log + 1000, publish_time=log + 1000,
                sequence=k)
        w.finish()
    return path


def test_report_of_a_bare_file_runs_on_header_stamps(tmp_path, capsys):
    from flexarm_nodes.cli.bag_series import load_run

    f = write_bare(tmp_path / 'run.mcap')
    run = load_run(f)
    assert run.time_base == 'header stamps'
    assert run.joints.t == pytest.approx(np.arange(N) * 0.002)
    assert run.strain.t[-1] == pytest.approx((N - 1) * 0.002)  # 0.398 s, not 2 s
    assert main(['report', str(f)]) == 0
    out = tmp_path / 'run_report'
    assert {'joint_angles.png', 'strain.png'} <= {p.name for p in out.glob('*.png')}
    assert 'record 0.398 s' in capsys.readouterr().out


def test_play_of_a_bare_file(tmp_path, procs, status_watch):
    f = write_bare(tmp_path / 'run.mcap')
    procs.start('recorder', node_argv('recorder', params={
        'out': str(tmp_path / 'out'), 'include_regex': 'joint_states'}))
    procs.start('player', node_argv('player', params={
        'bag': str(f), 'wait_for_subscribers': 20.0, 'rate': 5.0}))
    status_watch(lambda v: int(v.get('/flexarm/joint_states.count', 0)) >= N, timeout=60)
