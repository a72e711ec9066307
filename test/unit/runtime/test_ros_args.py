"""A node's command line is checked before rclpy reads it: a missing or malformed params file,
stray arguments, and rcl's own parse failures each become one line naming the bad value."""
from __future__ import annotations

import pytest

from flexarm_nodes.runtime.ros_args import (
    check_ros_args,
    params_file_reason,
    rcl_reason,
    ros_blocks,
)

GOOD = '/**:\n  ros__parameters:\n    sensor_rate: 500.0\n'


def write(tmp_path, text: str, name: str = 'p.yaml') -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_ros_blocks_split_ros_and_other_arguments():
    argv = ['prog', 'x', '--ros-args', '-p', 'a:=1', '--', 'y', '--ros-args', '-r', 'b:=c']
    assert ros_blocks(argv) == (['-p', 'a:=1', '-r', 'b:=c'], ['x', 'y'])


def test_a_good_command_line_passes(tmp_path):
    path = write(tmp_path, GOOD)
    argv = ['plant_sim', '--ros-args', '-r', '__ns:=/flexarm', '--params-file', path,
            '-p', 'robot:=tudora3']
    assert check_ros_args(argv) is None
    assert check_ros_args(['plant_sim']) is None


def test_nested_namespace_params_file_passes(tmp_path):
    path = write(tmp_path, '/flexarm:\n  plant_sim:\n    ros__parameters: {a: 1}\n')
    assert params_file_reason(path) is None


@pytest.mark.parametrize('text, words', [
    ('/**:\n  ros__parameters: {sensor_rate: [\n', ('not valid YAML', 'line 3')),
    ('just a string\n', ('top level is a str', 'ros__parameters')),
    ('- a\n- b\n', ('top level is a list',)),
    ('', ('empty',)),
    ('foo: 1\n', ("'foo'", 'ros__parameters', 'got 1')),
    ('\x00\x01', ('not valid YAML',)),
])
def test_malformed_params_file_is_named_with_its_reason(tmp_path, text, words):
    path = write(tmp_path, text)
    why = check_ros_args(['prog', '--ros-args', '--params-file', path])
    assert why is not None and why.startswith(f'--params-file {path}: ')
    assert '\n' not in why
    for w in words:
        assert w in why


def test_missing_params_file_or_directory(tmp_path):
    missing = str(tmp_path / 'nope.yaml')
    assert check_ros_args(['p', '--ros-args', '--params-file', missing]) == \
        f'--params-file {missing}: no such file'
    assert check_ros_args(['p', '--ros-args', '--params-file', str(tmp_path)]) == \
        f'--params-file {tmp_path}: not a file'
    assert check_ros_args(['p', '--ros-args', '--params-file']) == \
        '--params-file needs a file name'


def test_stray_arguments_are_refused():
    why = check_ros_args(['plant_sim', '--bogus', '--ros-args', '-p', 'a:=1'])
    assert why.startswith('unrecognized arguments: --bogus')


class RCLError(Exception):
    pass


class UnknownROSArgsError(Exception):
    pass


def test_rcl_messages_lose_their_source_locations():
    err = RCLError("failed to initialize rcl: Couldn't parse params file: '--params-file "
                   "x.yaml'. Error: Cannot have a value before ros__parameters at line 2, at "
                   "/project/src/parse.c:782, at /project/src/rcl/arguments.c:415")
    assert rcl_reason(err) == ("Couldn't parse params file: '--params-file x.yaml'. Error: "
                               "Cannot have a value before ros__parameters at line 2")
    assert rcl_reason(UnknownROSArgsError("['--bogus', '-x']")) == \
        'unknown ROS arguments: --bogus, -x'


@pytest.mark.ros
@pytest.mark.parametrize('args, words', [
    (['--ros-args', '-p'], ('trailing -p',)),
    (['--ros-args', '--bogus'], ('unknown ROS arguments: --bogus',)),
    (['--ros-args', '-r', '__ns:=noslash'], ("'-r __ns:=noslash'",)),
])
def test_init_rclpy_turns_rcl_failures_into_one_line(capfd, args, words):
    from flexarm_nodes.runtime.ros_args import init_rclpy

    why = init_rclpy(['prog', *args])
    assert why is not None and '\n' not in why and ' at /' not in why
    for w in words:
        assert w in why
    assert capfd.readouterr().err == ''      # rcl's own "[ERROR] … [rcl]" line is swallowed
