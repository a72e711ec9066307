"""Bad input, table-driven: every malformed input is rejected with a one-line reason.

One row per input: what is sent, how it is delivered, and the words its one-line reason
must contain (the bad value, where there is one). Two kinds of delivery:

- a command run as a subprocess (`flexarm …`, a node executable): exit code 2, exactly one
  non-empty line on stderr holding the words, no "Traceback" in stdout or stderr;
- a message or a parameter change sent from this process to one running graph (plant_sim
  tudora3 in lockstep + velocity_controller + mpc_planner, shared by the rows): the node's
  rejection (its `status`, or the SetParameters result) carries the words, and nothing
  moves: every joint stays within MOVE_TOL of where it was before the row.

Rows on a recorded bag also check that the bag is byte for byte unchanged and still reads
(rosbags) after the rejected command. Run the table alone:

    python -m pytest -q test/integration/test_bad_input.py
"""
from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from flexarm_nodes.runtime.launcher import ProcessGroup, node_argv
from test.integration.conftest import spin_until

NAMES = ('joint1', 'joint2', 'joint3')
Q0 = [0.0, -0.5, 0.5]         # start configuration of the live graph [rad]
MOVE_TOL = 5e-3               # rad: "nothing moves" (a rejected input changes no joint more)
AFTER_SAMPLES = 50            # joint_states samples watched after each rejection (0.1 s)
REST_SPEED = 2e-3             # rad/s: the graph is at rest before the first row
CMD_TIMEOUT_S = 60.0          # a command that has not refused its input by then has failed
GRAPH_UP_S = 180.0            # deadline for the live graph to start and come to rest

CONFIG = Path(__file__).resolve().parents[2] / 'config'


@dataclass(frozen=True)
class Row:
    """via: 'flexarm' (argv of the CLI), 'node' (argv of a node module), 'bag' (flexarm argv
    on the recorded bag), 'goal' / 'trajectory' / 'motor_effort' / 'damping_velocity' (a
    message on that topic), 'param' ((node, name, value) through SetParameters), 'goal_cli'
    (flexarm goal argv while the graph runs). `{name}` in argv is a file of `inputs`."""

    via: str
    value: Any
    expect: tuple[str, ...]


def row(via: str, value, *expect: str, marks=()):
    ident = f'{via}:{value if isinstance(value, str) else " ".join(map(str, value))}'
    return pytest.param(Row(via, value, expect), id=ident[:90], marks=marks)


ROS = (pytest.mark.ros,)
NAN = float('nan')

TABLE = [
    # ------------------------------------------------ flexarm goal
    row('flexarm', ['goal', 'a', 'b', 'c'], "invalid float value: 'a'"),
    row('flexarm', ['goal', '0', '0'], 'expected 3 joint positions, got 2'),
    row('flexarm', ['goal', '0', '0', '0', '--timeout', '-1'], '--timeout -1'),
    row('flexarm', ['goal', '0', '0', '0', '--cancel'], '--cancel takes no joint angles'),
    row('flexarm', ['goal', '0', '0', '0', '--robot', 'nosuch'], "robot 'nosuch' not found"),
    # ------------------------------------------------ flexarm on a path that is no bag
    row('flexarm', ['play', '{missing}'], 'no such file or directory'),
    row('flexarm', ['report', '{not_a_bag}'], 'no metadata.yaml'),
    row('flexarm', ['bag', 'info', '{not_a_bag}'], 'no metadata.yaml'),
    row('flexarm', ['bag', 'recover', '{missing}'], 'not a directory'),
    row('flexarm', ['bag', 'recover', '{not_a_bag}'], 'no <name>_<i>.mcap files'),
    row('flexarm', ['identify', '{missing}'], 'no such file or directory'),
    row('flexarm', ['bag', 'info', '{truncated_bag}'], 'truncated_0.mcap', 'unreadable'),
    row('flexarm', ['bag', 'info', '--check', '{corrupt_bag}'], 'corrupt_0.mcap',
        'corrupt data'),
    row('flexarm', ['report', '{empty_mcap_bag}'], 'not an MCAP file'),
    row('flexarm', ['play', '{bad_metadata_bag}'], 'metadata.yaml', 'not valid YAML'),
    # ------------------------------------------------ flexarm bringup: scenario files
    row('flexarm', ['bringup', 'no_such_scenario'], "scenario 'no_such_scenario' not found"),
    row('flexarm', ['bringup', '{scenario_bad_yaml}'], 'not valid YAML'),
    row('flexarm', ['bringup', '{scenario_negative_duration}'], 'duration = -5.0',
        'must be >= 0'),
    row('flexarm', ['bringup', '{scenario_unknown_field}'], 'colour', 'unknown field'),
    row('flexarm', ['bringup', '{scenario_unknown_node}'], "node 'warp_core'"),
    row('flexarm', ['bringup', '{scenario_unknown_robot}'], "robot 'nosuch' not found"),
    row('flexarm', ['bringup', '{scenario_bad_choice}'], "clock_mode = 'sometimes'",
        marks=ROS),
    row('flexarm', ['bringup', 'tudora3_plant_only', '--param', 'plant_sim.sensor_rate'],
        "--param 'plant_sim.sensor_rate'", 'NODE.KEY=VALUE'),
    # ------------------------------------------------ flexarm robots: robot files
    row('flexarm', ['robots', '{robot_bad_yaml}'], 'not valid YAML'),
    row('flexarm', ['robots', '{robot_missing_field}'], 'missing field link.modulus'),
    row('flexarm', ['robots', '{robot_negative_modulus}'], 'link.modulus = -70000000000.0',
        'must be > 0'),
    row('flexarm', ['robots', '{robot_string_length}'], "link.length = 'abc'"),
    row('flexarm', ['robots', '{robot_tudora_duplicate_joint}'], 'must be unique'),
    # ------------------------------------------------ command-line arguments
    row('flexarm', ['no_such_command'], "invalid choice: 'no_such_command'"),
    row('flexarm', ['goal', '0', '0', '0', '--bogus'], 'unrecognized arguments: --bogus'),
    row('flexarm', ['play', '{missing}', '--rate', '0'], '--rate 0.0'),
    row('flexarm', ['record', '--out', '{missing}', '-x', '['], "-x '['",
        'not a valid regular expression'),
    row('flexarm', ['identify', '{not_a_bag}', '--out', '{not_a_bag}'], 'is a directory'),
    # ------------------------------------------------ node executables: -p values
    row('node', ['plant_sim', '--ros-args', '-p', 'sensor_rate:=fast'], "'fast'",
        'sensor_rate', marks=ROS),
    row('node', ['plant_sim', '--ros-args', '-p', 'sensor_rate:=1e9'],
        'sensor_rate = 1000000000.0 out of range', marks=ROS),
    row('node', ['plant_sim', '--ros-args', '-p', 'clock_mode:=sometimes'],
        "clock_mode = 'sometimes'", marks=ROS),
    row('node', ['plant_sim', '--ros-args', '-p', 'initial_q:=[0.0,0.0]'],
        'initial_q = [0.0, 0.0]', 'expected 3 values', marks=ROS),
    row('node', ['velocity_controller', '--ros-args', '-p', 'robot:={robot_negative_modulus}'],
        'link.modulus = -70000000000.0', marks=ROS),
    # ------------------------------------------------ node executables: params files, flags
    row('node', ['plant_sim', '--ros-args', '--params-file', '{missing}'],
        '--params-file', 'no such file'),
    row('node', ['plant_sim', '--ros-args', '--params-file', '{params_bad_yaml}'],
        'params_bad_yaml.yaml', 'not valid YAML'),
    row('node', ['plant_sim', '--ros-args', '--params-file', '{params_not_a_mapping}'],
        'params_not_a_mapping.yaml', 'top level is a str'),
    row('node', ['plant_sim', '--ros-args', '--params-file', '{params_no_ros_parameters}'],
        'params_no_ros_parameters.yaml', 'ros__parameters'),
    row('node', ['plant_sim', '--ros-args', '--params-file', '{params_wrong_type}'],
        "'fast'", 'sensor_rate', marks=ROS),
    row('node', ['plant_sim', '--bogus'], 'unrecognized arguments: --bogus'),
    row('node', ['plant_sim', '--ros-args', '--bogus'], 'unknown ROS arguments: --bogus'),
    row('node', ['plant_sim', '--ros-args', '-p'], 'trailing -p'),
    row('node', ['inner_cascade', '--nodes', 'estimater'], "--nodes 'estimater'"),
    row('node', ['mpc_planner', '--ros-args', '-p', 'beta:=[1.0,"x"]'], "beta:=[1.0,\"x\"]"),
    # ------------------------------------------------ a recorded bag survives a rejected command
    row('bag', ['record', '--out', '{bag}'], 'already exists'),
    row('bag', ['identify', '{bag}', '--out', '{bag}/metadata.yaml'], 'never overwritten'),
    row('bag', ['report', '{bag}', '--out', '{bag}/metadata.yaml'], 'not a directory'),
    row('bag', ['bringup', 'tudora3_plant_only', '--record', '--out', '{bag_parent}'],
        'exists'),
    # (live rows last: the lockstep graph starts with the first of them and runs to the end)
    # ------------------------------------------------ live graph: goals on `goal`
    row('goal', ((), [0.1, NAN, 0.0]), 'goal[1] = nan', 'finite', marks=ROS),
    row('goal', ((), [0.1, 0.2]), 'expected 3 joint positions, got 2', marks=ROS),
    row('goal', (('joint1', 'elbow', 'joint3'), [0.1, 0.1, 0.1]), "unknown joint 'elbow'",
        marks=ROS),
    row('goal', ((), [9.0, -0.5, 0.5]), 'joint1 = 9 rad outside its limits', marks=ROS),
    row('goal', ((), [float('inf'), 0.0, 0.0]), 'inf', 'finite', marks=ROS),
    # ------------------------------------------------ live graph: trajectory_command
    row('trajectory', 'times not increasing', 'point 2', 'times must increase strictly',
        marks=ROS),
    row('trajectory', 'nan position', 'nan', marks=ROS),
    row('trajectory', 'start far from the arm', 'first point', marks=ROS),
    row('trajectory', 'over the velocity limit', 'exceeds the limit', marks=ROS),
    row('trajectory', 'unknown joint', "'elbow'", marks=ROS),
    # ------------------------------------------------ live graph: runtime parameters
    row('param', ('velocity_controller', 'reference_timeout', -1.0),
        'reference_timeout = -1.0 out of range', marks=ROS),
    # the node checks the value against its declared row before rclpy's own type check, so
    # the reason names the parameter and the value
    row('param', ('velocity_controller', 'bandwidth_hz', 'fast'),
        "bandwidth_hz = 'fast': expected float", marks=ROS),
    row('param', ('velocity_controller', 'acceleration_max', [-1.0]), 'acceleration_max',
        '> 0', marks=ROS),
    row('param', ('velocity_controller', 'robot', 'piezo_link'), 'read-only', marks=ROS),
    row('param', ('mpc_planner', 'beta', -1.0), 'beta = -1.0 out of range', marks=ROS),
    row('param', ('mpc_planner', 'beta', NAN), 'beta = nan', 'finite', marks=ROS),
    row('param', ('plant_sim', 'clock_mode', 'lockstep'), 'read-only', marks=ROS),
    row('param', ('plant_sim', 'marker_exaggeration', True),
        'marker_exaggeration = True: expected float', marks=ROS),
    # rclpy's reason leaves the list of names empty
    row('param', ('plant_sim', 'no_such_parameter', 1.0), 'undeclared parameter', marks=ROS),
    # ------------------------------------------------ live graph: command streams
    row('motor_effort', (NAMES, [NAN, 0.0, 0.0]), 'motor_effort dropped', marks=ROS),
    row('motor_effort', (('joint1', 'joint2'), [1.0, 1.0]), 'motor_effort dropped',
        marks=ROS),
    row('damping_velocity', (NAMES, [NAN, 0.0, 0.0]), 'nan', marks=ROS),
    row('damping_velocity', (('joint1', 'joint2'), [0.1, 0.1]), 'damping_velocity',
        marks=ROS),
    # ------------------------------------------------ a rejected `flexarm goal` moves nothing
    row('goal_cli', ['goal', '0.1', 'nan', '0'], 'goal[1] = nan', marks=ROS),
    row('goal_cli', ['goal', '--deg', '400', '0', '0'], 'joint1', 'outside its limits',
        marks=ROS),
]


# ---------------------------------------------------------------- the one test
@pytest.mark.parametrize('case', TABLE)
def test_bad_input_is_rejected_with_one_line(case: Row, request, inputs, sandbox_domain):
    if case.via in ('flexarm', 'node', 'bag'):
        before = bag_state(inputs['bag']) if case.via == 'bag' else None
        argv = [a.format(**inputs) for a in case.value]
        line = refused_command(argv, node=case.via == 'node', domain=sandbox_domain)
        assert_words(line, case.expect)
        if before is not None:
            assert bag_state(inputs['bag']) == before, 'the recorded bag changed'
        return
    graph = request.getfixturevalue('graph')
    q_before = graph.joints()
    if case.via == 'goal_cli':
        line = refused_command(list(case.value), node=False)
    else:
        line = DELIVER[case.via](graph, case.value)
    assert_words(line, case.expect)
    graph.watch(AFTER_SAMPLES)
    moved = np.max(np.abs(graph.joints() - q_before))
    assert moved < MOVE_TOL, f'a joint moved {moved:.4f} rad after the rejected input'


def assert_words(line: str, words) -> None:
    assert line and '\n' not in line, repr(line)
    for w in words:
        assert w in line, f'{w!r} not in {line!r}'


# ---------------------------------------------------------------- commands
def refused_command(argv: list[str], node: bool, domain: int | None = None) -> str:
    """Run `flexarm argv` (or the node module argv[0] with argv[1:]) in ROS domain `domain`
    (None: the test's); it must exit 2 with one non-empty stderr line and no traceback.
    Returns that line."""
    if node:
        cmd = [sys.executable, '-m', f'flexarm_nodes.nodes.{argv[0]}', *argv[1:]]
    else:
        cmd = [sys.executable, '-m', 'flexarm_nodes.cli.main', *argv]
    env = dict(os.environ)
    if domain is not None:
        env['ROS_DOMAIN_ID'] = str(domain)
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=CMD_TIMEOUT_S,
                         stdin=subprocess.DEVNULL, env=env)
    out = res.stdout + res.stderr
    assert 'Traceback' not in out, out[-3000:]
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert res.returncode == 2, f'exit {res.returncode}: {out[-2000:]}'
    assert len(lines) == 1, res.stderr
    return lines[0]


def sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def bag_state(bag: str) -> tuple:
    """(file name → hash, message count read back by rosbags) of a bag directory."""
    from rosbags.rosbag2 import Reader

    files = {p.name: sha(p) for p in sorted(Path(bag).iterdir())}
    with Reader(bag) as reader:
        count = sum(1 for _ in reader.messages())
        assert count == reader.message_count > 0
    return files, count


# ---------------------------------------------------------------- input files
def _write(path: Path, text: str) -> str:
    path.write_text(text)
    return str(path)


def _edited(src: Path, dst: Path, *edits: tuple[str, str]) -> str:
    """`src` with each (old, new) replaced once, written to `dst`."""
    text = src.read_text()
    for old, new in edits:
        assert old in text, f'{old!r} not in {src}'
        text = text.replace(old, new, 1)
    return _write(dst, text)


def _bag_copy(src: Path, dst: Path) -> Path:
    """A copy of the one-file bag `src` named `dst` (its file renamed as a recorder would)."""
    old, new = f'{src.name}_0.mcap', f'{dst.name}_0.mcap'
    dst.mkdir()
    (dst / new).write_bytes((src / old).read_bytes())
    meta = (src / 'metadata.yaml').read_text()
    assert old in meta
    (dst / 'metadata.yaml').write_text(meta.replace(old, new))
    return dst


@pytest.fixture(scope='module')
def sandbox_domain():
    """A second ROS domain for the command rows: a command that wrongly started would not
    reach the live graph."""
    from flexarm_nodes.runtime.domain import acquire_domain_id, release_domain_id

    did = acquire_domain_id()
    yield did
    release_domain_id(did)


@pytest.fixture(scope='module')
def inputs(tmp_path_factory) -> dict[str, str]:
    """Every malformed file the table names, and a recorded bag ({bag})."""
    from flexarm_nodes.cli.sample_bag import write_sample_bag

    d = tmp_path_factory.mktemp('bad_input')
    robots, scenarios = CONFIG / 'robots', CONFIG / 'scenarios'
    files = {'missing': str(d / 'missing.yaml'), 'not_a_bag': str(d / 'empty_dir')}
    (d / 'empty_dir').mkdir()
    (d / 'run').mkdir()
    bag = d / 'run' / 'bag'
    write_sample_bag(bag, poses=(0.3,), move_s=0.3, rest_s=1.5, sensor_rate=200.0)
    files.update(bag=str(bag), bag_parent=str(d / 'run'))
    truncated = _bag_copy(bag, d / 'truncated')
    mcap = truncated / 'truncated_0.mcap'
    mcap.write_bytes(mcap.read_bytes()[:len(mcap.read_bytes()) // 2])
    corrupt = _bag_copy(bag, d / 'corrupt')
    mcap = corrupt / 'corrupt_0.mcap'
    data = bytearray(mcap.read_bytes())
    at = len(data) // 4       # inside the (CRC-checked, compressed) chunk of the messages
    data[at:at + 400] = bytes(b ^ 0xA5 for b in data[at:at + 400])
    mcap.write_bytes(bytes(data))
    empty = _bag_copy(bag, d / 'empty_mcap')
    (empty / 'empty_mcap_0.mcap').write_bytes(b'')
    bad_meta = _bag_copy(bag, d / 'bad_metadata')
    (bad_meta / 'metadata.yaml').write_text('rosbag2_bagfile_information: [\n')
    files.update(truncated_bag=str(truncated), corrupt_bag=str(corrupt),
                 empty_mcap_bag=str(empty), bad_metadata_bag=str(bad_meta))

    plant_only = scenarios / 'tudora3_plant_only.yaml'
    for name, *edits in (
            ('negative_duration', ('duration: 5.0', 'duration: -5.0')),
            ('unknown_field', ('metrics: []', 'metrics: []\ncolour: red')),
            ('unknown_node', ('- node: plant_sim', '- node: warp_core')),
            ('unknown_robot', ('robot: tudora3', 'robot: nosuch'))):
        files[f'scenario_{name}'] = _edited(plant_only, d / f'scenario_{name}.yaml', *edits)
    # duration 0 (until stopped): only the node's refusal can end the run
    files['scenario_bad_choice'] = _write(d / 'scenario_bad_choice.yaml', (
        'robot: piezo_link\nduration: 0\nnodes:\n  - node: plant_sim\n'
        '    params: {clock_mode: sometimes}\n'))
    files['scenario_bad_yaml'] = _write(d / 'scenario_bad_yaml.yaml', 'name: x\nrobot: [\n')

    piezo = robots / 'piezo_link.yaml'
    files['robot_bad_yaml'] = _write(d / 'robot_bad_yaml.yaml', 'name: x\nmodel: [\n')
    files['robot_missing_field'] = _edited(piezo, d / 'robot_missing_field.yaml',
                                           ('  modulus: 7.0e+10 ', '  # no modulus '))
    files['robot_negative_modulus'] = _edited(piezo, d / 'robot_negative_modulus.yaml',
                                              ('modulus: 7.0e+10 ', 'modulus: -7.0e+10 '))
    files['robot_string_length'] = _edited(piezo, d / 'robot_string_length.yaml',
                                           ('length: 0.65 ', 'length: abc '))
    files['robot_tudora_duplicate_joint'] = _edited(
        robots / 'tudora3.yaml', d / 'robot_tudora_duplicate_joint.yaml',
        ('  - name: joint2', '  - name: joint1'))

    files['params_bad_yaml'] = _write(d / 'params_bad_yaml.yaml',
                                      '/**:\n  ros__parameters: {sensor_rate: [\n')
    files['params_not_a_mapping'] = _write(d / 'params_not_a_mapping.yaml', 'just text\n')
    files['params_no_ros_parameters'] = _write(d / 'params_no_ros_parameters.yaml',
                                               'sensor_rate: 500.0\n')
    files['params_wrong_type'] = _write(d / 'params_wrong_type.yaml',
                                        '/**:\n  ros__parameters:\n    sensor_rate: fast\n')
    return files


# ---------------------------------------------------------------- the live graph
class Graph:
    """The test side of the shared graph: joint_states and status in, bad inputs out."""

    def __init__(self, ctx) -> None:
        from rcl_interfaces.srv import SetParameters
        from rclpy.experimental import EventsExecutor
        from rclpy.node import Node

        from flexarm_msgs_py import convert as cv
        from flexarm_msgs_py.qos import topic_qos
        from flexarm_msgs_py.topics import topic

        self.node = Node('bad_input', namespace='/flexarm', context=ctx)
        self.samples = 0
        self.quiet = 0                      # consecutive samples at rest
        self.q: np.ndarray | None = None
        self.v: np.ndarray | None = None
        self.status: dict[str, list] = {'plant_sim': [], 'velocity_controller': [],
                                        'mpc_planner': []}

        def on_joints(msg):   # unchecked: a NaN position must show as movement
            self.q = np.array(msg.position, dtype=float)
            self.v = np.array(msg.velocity, dtype=float)
            self.samples += 1
            self.quiet = self.quiet + 1 if np.max(np.abs(self.v)) < REST_SPEED else 0

        def on_status(msg):
            for e in cv.read_status(msg):
                if e.name in self.status:
                    self.status[e.name].append((e.message, dict(e.values)))

        for key, cb in (('joint_states', on_joints), ('status', on_status)):
            spec = topic(key)
            self.node.create_subscription(spec.msg_class(), spec.name, cb, topic_qos(key))
        self.pub = {}
        for key in ('goal', 'trajectory_command', 'motor_effort', 'damping_velocity'):
            spec = topic(key)
            self.pub[key] = self.node.create_publisher(spec.msg_class(), spec.name,
                                                       topic_qos(key))
        self.params = {n: self.node.create_client(SetParameters, f'/flexarm/{n}/set_parameters')
                       for n in self.status}
        self.executor = EventsExecutor(context=ctx)
        self.executor.add_node(self.node)

    def spin_until(self, cond, timeout: float) -> bool:
        return spin_until(self.executor, cond, timeout)

    def missing(self) -> list[str]:
        """What the graph has not shown yet (empty: ready)."""
        return (['joint_states'] * (self.q is None)
                + [f'{n} status' for n, s in self.status.items() if not s]
                + [f'a reader of {k}' for k, p in self.pub.items()
                   if p.get_subscription_count() == 0]
                + [f'{n}/set_parameters' for n, c in self.params.items()
                   if not c.service_is_ready()])

    def joints(self) -> np.ndarray:
        return self.q.copy()

    def watch(self, samples: int, timeout: float = 30.0) -> None:
        """Receive `samples` more joint_states (the arm keeps running in real time)."""
        target = self.samples + samples
        assert self.spin_until(lambda: self.samples >= target, timeout), 'joint_states stopped'

    def resend_until(self, send, answered, timeout: float = 20.0) -> None:
        """send() every 0.5 s until answered() (a first sample may be lost while a reader
        matches), at most `timeout` s."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            send()
            if self.spin_until(answered, 0.5):
                return
        raise AssertionError('the node never answered the bad input')

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()


@pytest.fixture(scope='module')
def graph(tmp_path_factory, request):
    """plant_sim (tudora3, lockstep) + velocity_controller + mpc_planner, started once for
    every live row, stopped (logs shown if a row failed) at the end of the module."""
    import rclpy

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    group = ProcessGroup(log_dir=tmp_path_factory.mktemp('bad_input_graph'))
    failed_before = request.session.testsfailed
    g = None
    show_logs = False
    try:
        # lockstep: every sample waits for its motor_effort, so the loop is the same however
        # loaded the machine is (a real-time or free-running plant that a late controller
        # cannot keep up with skips or holds samples, and the velocity loop goes unstable)
        group.start('plant_sim', node_argv('plant_sim', params={
            'robot': 'tudora3', 'clock_mode': 'lockstep', 'lockstep_inputs': ['motor_effort'],
            'initial_q': Q0, 'marker_rate': 0.0, 'status_rate': 10.0}))
        group.start('velocity_controller', node_argv('velocity_controller', params={
            'robot': 'tudora3', 'lockstep': True, 'reference_period': 0.05,
            'status_period': 0.1}))
        group.start('mpc_planner', node_argv('mpc_planner', params={
            'robot': 'tudora3', 'lockstep': True}))
        g = Graph(ctx)
        assert g.spin_until(lambda: not g.missing(), GRAPH_UP_S), \
            f'graph not up: alive {group.alive()}, missing {g.missing()}'
        # the velocity loop takes over from the plant's stale-command brake: wait for rest
        assert g.spin_until(lambda: g.quiet >= AFTER_SAMPLES, GRAPH_UP_S), \
            f'the arm did not come to rest: q = {g.q}, v = {g.v}'
    except BaseException:
        show_logs = True
        raise
    else:
        yield g
    finally:
        group.stop()
        if show_logs or request.session.testsfailed > failed_before:
            for child in group.children:
                print(f'----- {child.name} (exit {child.proc.returncode}) -----\n'
                      f'{group.log_text(child.name)[-4000:]}')
        if g is not None:
            g.close()
        if ctx.ok():
            rclpy.shutdown(context=ctx)


# ---------------------------------------------------------------- live deliveries
_GOAL_IDS = iter(range(1_000_000))


def deliver_goal(g: Graph, value) -> str:
    from flexarm_msgs_py import convert as cv

    names, positions = value
    goal_id = f'bad-input-{next(_GOAL_IDS)}'
    msg = cv.make_joint_state(list(names), 0, position=list(positions))
    msg.header.frame_id = goal_id

    def answer():
        for _text, v in g.status['mpc_planner']:
            if v.get('goal_id') == goal_id and 'event' in v:
                return v
        return None

    g.resend_until(lambda: g.pub['goal'].publish(msg), lambda: answer() is not None)
    v = answer()
    assert v['event'] == 'rejected', v
    return v['reason']


def trajectory_msg(kind: str, q: np.ndarray):
    """A malformed JointTrajectory of `kind` starting at the arm's position `q`."""
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    names = list(NAMES)
    small = np.array([0.01, 0.0, 0.0])
    points = {
        'times not increasing': [(0.0, q), (1.0, q + small), (0.5, q + 2 * small)],
        'nan position': [(0.0, q), (1.0, q + np.array([NAN, 0.0, 0.0]))],
        'start far from the arm': [(0.0, q + np.array([0.5, 0.0, 0.0])), (2.0, q)],
        'over the velocity limit': [(0.0, q), (0.5, q + np.array([2.5, 0.0, 0.0]))],
        'unknown joint': [(0.0, q), (1.0, q + small)],
    }[kind]
    if kind == 'unknown joint':
        names = ['joint1', 'elbow', 'joint3']
    msg = JointTrajectory()
    msg.joint_names = names
    for t, pos in points:
        p = JointTrajectoryPoint()
        p.positions = [float(x) for x in pos]
        p.time_from_start = Duration(sec=int(t), nanosec=int(round((t % 1) * 1e9)))
        msg.points.append(p)
    return msg


def deliver_trajectory(g: Graph, kind: str) -> str:
    seen = len(g.status['velocity_controller'])
    msg = trajectory_msg(kind, g.joints())

    def rejection():
        for text, _v in g.status['velocity_controller'][seen:]:
            if text.startswith('trajectory rejected') or text.startswith('trajectory accepted'):
                return text
        return None

    g.resend_until(lambda: g.pub['trajectory_command'].publish(msg),
                   lambda: rejection() is not None)
    assert rejection().startswith('trajectory rejected'), rejection()
    return rejection()


def parameter_msg(name: str, value):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue

    pv = ParameterValue()
    if isinstance(value, bool):
        pv.type, pv.bool_value = ParameterType.PARAMETER_BOOL, value
    elif isinstance(value, float):
        pv.type, pv.double_value = ParameterType.PARAMETER_DOUBLE, value
    elif isinstance(value, str):
        pv.type, pv.string_value = ParameterType.PARAMETER_STRING, value
    else:
        pv.type, pv.double_array_value = ParameterType.PARAMETER_DOUBLE_ARRAY, list(value)
    return Parameter(name=name, value=pv)


def deliver_param(g: Graph, value) -> str:
    from rcl_interfaces.srv import SetParameters

    node, name, v = value
    fut = g.params[node].call_async(SetParameters.Request(parameters=[parameter_msg(name, v)]))
    assert g.spin_until(fut.done, 30), f'{node}/set_parameters did not answer'
    result = fut.result().results[0]
    assert not result.successful, f'{node}: {name} = {v!r} was accepted'
    return result.reason


def _ignored(values: dict, prefix: str) -> int:
    return sum(int(v) for k, v in values.items() if k.startswith(f'{prefix}_ignored_'))


def deliver_motor_effort(g: Graph, value) -> str:
    from flexarm_msgs_py import convert as cv

    names, effort = value
    seen = len(g.status['plant_sim'])
    dropped = int(g.status['plant_sim'][-1][1]['dropped_commands'])
    msg = cv.make_joint_state(list(names), 0, effort=list(effort))

    def reason():
        for text, v in g.status['plant_sim'][seen:]:
            if int(v['dropped_commands']) > dropped and 'motor_effort dropped' in text:
                return next(t for t in text.split('; ') if 'motor_effort dropped' in t)
        return None

    g.resend_until(lambda: g.pub['motor_effort'].publish(msg), lambda: reason() is not None)
    return reason()


def deliver_damping_velocity(g: Graph, value) -> str:
    from flexarm_msgs_py import convert as cv

    names, xi = value
    last = g.status['velocity_controller'][-1][1]
    before = _ignored(last, 'damping_velocity')

    def reason():
        v = g.status['velocity_controller'][-1][1]
        if _ignored(v, 'damping_velocity') > before:
            return v['damping_velocity_last_rejection']
        return None

    def send():
        g.pub['damping_velocity'].publish(cv.make_joint_state(
            list(names), 0, velocity=list(xi)))

    g.resend_until(send, lambda: reason() is not None)
    return reason()


DELIVER = {'goal': deliver_goal, 'trajectory': deliver_trajectory, 'param': deliver_param,
           'motor_effort': deliver_motor_effort, 'damping_velocity': deliver_damping_velocity}

