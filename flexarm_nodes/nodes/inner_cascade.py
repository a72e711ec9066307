"""inner_cascade: estimator, vibration_damping and velocity_controller in one process.

The same three nodes as their own executables (same names, topics, parameters, status),
composed into one process and one EventsExecutor, like an rclcpp component container: the
sensor → estimate → damping_velocity → motor_effort chain then runs without process switches
(bench/cascade.py measures this layout, a process per node, and the `split` one named
below). Parameters are given per node the ROS way, in a params file keyed by each
node's fully qualified name (`/**` for all of them):

    inner_cascade --ros-args -r __ns:=/flexarm --params-file cascade.yaml

    # cascade.yaml
    /flexarm/estimator:
      ros__parameters: {robot: fem_link, n_modes: 6}
    /flexarm/vibration_damping:
      ros__parameters: {robot: fem_link, n_modes: 6, law: lqr_hybrid}
    /**:
      ros__parameters: {thread_priority: 50}

A plain `-p name:=value` reaches every node that declares `name`. `--nodes` picks a
subset in chain order (e.g. `--nodes vibration_damping,velocity_controller` for strain
feedback, which needs no estimator; `--nodes estimator,vibration_damping` with the
velocity_controller in its own process keeps the torque path off the estimator's thread,
which bench/cascade.py measured best at 500 Hz on a 2-core machine).
"""
from __future__ import annotations

import argparse
import sys

COMPONENTS = ('estimator', 'vibration_damping', 'velocity_controller')


def _factories(names: list[str]):
    from flexarm_nodes.nodes.estimator import EstimatorNode
    from flexarm_nodes.nodes.velocity_controller import VelocityControllerNode
    from flexarm_nodes.nodes.vibration_damping import VibrationDampingNode

    classes = {'estimator': EstimatorNode, 'vibration_damping': VibrationDampingNode,
               'velocity_controller': VelocityControllerNode}
    return [classes[n] for n in names]


def parse_nodes(text: str) -> list[str]:
    """'a,b' → the named components in chain order; unknown or empty names → ValueError."""
    names = [n.strip() for n in text.split(',') if n.strip()]
    unknown = [n for n in names if n not in COMPONENTS]
    if unknown or not names:
        raise ValueError(f'--nodes {text!r}: expected a comma-separated subset of '
                         f'{", ".join(COMPONENTS)}')
    return [n for n in COMPONENTS if n in names]


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    ros_at = argv.index('--ros-args') if '--ros-args' in argv else len(argv)
    ap = argparse.ArgumentParser(prog='inner_cascade', description=__doc__.splitlines()[0])
    ap.add_argument('--nodes', default=','.join(COMPONENTS),
                    help=f'components to run, in chain order (default: {",".join(COMPONENTS)})')
    args = ap.parse_args(argv[1:ros_at])
    try:
        names = parse_nodes(args.nodes)
    except ValueError as err:
        print(f'inner_cascade: {err}', file=sys.stderr)
        return 2
    from flexarm_nodes.runtime.node_main import run_nodes

    return run_nodes(_factories(names), 'inner_cascade', [argv[0], *argv[ros_at:]])


if __name__ == '__main__':
    sys.exit(main())
