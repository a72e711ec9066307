"""CPU per 500 Hz cycle of each node of the realtime tudora3 graph, idle and moving.

Graph (each node its own process, as `flexarm bringup` runs it): plant_sim (tudora3, realtime,
initial_q [EAMPC] experiment 2's start), velocity_controller, vibration_damping
(strain_feedback, [EAMPC] Table 1 gains) and mpc_planner. The bench process observes: it
counts joint_states samples (taken serialized, so it keeps up) and sends goals the way
`flexarm goal` does (resent until the planner's status acknowledges the goal id).

Per run: start the graph, wait for joint_states, settle, then two windows of --window s wall
time each:
- idle: no goal (the planner plans every 50 ms toward nothing, the controllers hold);
- moving: goals alternating between two configurations, the next one sent as soon as the
  planner reports the current one reached, so the arm moves for the whole window.
Per process: CPU = utime + stime (/proc/<pid>/stat, all threads) over the window; % of a core
= CPU / wall; µs per cycle = CPU / joint_states samples the observer received in the window.
The graph's total is the sum of the four. Median over --repeats runs (a fresh graph each).
The host's speed, measured in the same invocation before each run while no node runs:
`host_rtf`, the in-process tudora3 SimLoop real-time factor of `bench/plant_speed.py` (fastest
of 3 repeats of 1 sim s). This host's speed moves 2-3x from day to day; the graph's CPU per
cycle over the SimLoop's own CPU per cycle (2 ms / host_rtf) is a ratio that moves far less,
and `slow_host_pct` scales the graph's share of a core to a host with --slow-rtf (default 20,
slower than any day measured here).
Every process started here is stopped on exit, on error, on Ctrl-C / SIGTERM and when
--time-limit passes. Last line:

    graph_core_pct=<idle>/<moving> plant_us=<idle>/<moving> controller_us=… damping_us=…
    planner_us=… samples_per_s=<idle>/<moving> host_rtf=<x> graph_simloop_cycles=<idle>/<moving>
    slow_host_pct=<idle>/<moving>

    .venv/bin/python bench/node_cpu.py [--repeats 3] [--window 10] [--time-limit 600]
        [--baseline TREE]   # also run the nodes from TREE, interleaved; ratios this/TREE
"""
from __future__ import annotations

import argparse
import os
import signal
import statistics
import sys
import tempfile
import time
from pathlib import Path

Q0 = [-1.5708, -0.7854, 1.5708]                 # [EAMPC] experiment 2's start
Q1 = [0.0, -0.7854, 1.5708]                     # joint 1 through π/2 and back (0.5 rad/s)
GAINS = [0.0022, 0.0, 0.0, 0.0, 0.0, -0.0075]   # [EAMPC] Table 1 strain-feedback gains
NODES = ('plant_sim', 'velocity_controller', 'vibration_damping', 'mpc_planner')
SHORT = {'plant_sim': 'plant', 'velocity_controller': 'controller',
         'vibration_damping': 'damping', 'mpc_planner': 'planner', 'inner_cascade': 'cascade'}
#: the processes of each layout (`composed`: the two 500 Hz controllers in one inner_cascade)
LAYOUTS = {'split': NODES,
           'composed': ('plant_sim', 'inner_cascade', 'mpc_planner')}
COMPOSED = {'split': (), 'composed': ('vibration_damping', 'velocity_controller')}
PHASES = ('idle', 'moving')


PERIOD_S = 0.002                                # the graph's 500 Hz cycle


def host_rtf() -> float:
    """The host's speed now: the in-process tudora3 SimLoop real-time factor (the figure of
    bench/plant_speed.py), the fastest of 3 repeats of 1 sim s."""
    from plant_speed import sim_loop

    return sim_loop('tudora3', 1.0, 3)[3]


class TimeLimit(Exception):
    """--time-limit passed."""


def node_params() -> dict[str, dict]:
    return {
        'plant_sim': dict(robot='tudora3', clock_mode='realtime', initial_q=list(Q0)),
        'velocity_controller': dict(robot='tudora3'),
        'vibration_damping': dict(robot='tudora3', law='strain_feedback', strain_gains=GAINS),
        'mpc_planner': dict(robot='tudora3'),
    }


def cpu_seconds(pid: int) -> float:
    """utime + stime of process `pid` (all its threads) [s]."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


class Observer:
    """joint_states counter + goal sender in the bench process (one rclpy node)."""

    def __init__(self, ctx) -> None:
        import rclpy
        from rclpy.experimental import EventsExecutor

        from flexarm_msgs_py.convert import read_status
        from flexarm_msgs_py.qos import topic_qos
        from flexarm_msgs_py.topics import topic

        self._read_status = read_status
        self.node = rclpy.create_node('node_cpu_observer', namespace='/flexarm', context=ctx)
        self.samples = 0
        self.planner: dict[str, str] = {}
        self.acked: set[str] = set()
        js, st, goal = topic('joint_states'), topic('status'), topic('goal')
        self.node.create_subscription(js.msg_class(), js.name, self._on_js,
                                      topic_qos('joint_states'), raw=True)
        self.node.create_subscription(st.msg_class(), st.name, self._on_status,
                                      topic_qos('status'))
        self.goal_pub = self.node.create_publisher(goal.msg_class(), goal.name,
                                                   topic_qos('goal'))
        self.executor = EventsExecutor(context=ctx)
        self.executor.add_node(self.node)
        self._serial = 0

    def _on_js(self, _data: bytes) -> None:
        self.samples += 1

    def _on_status(self, msg) -> None:
        for e in self._read_status(msg):
            if e.name == 'mpc_planner' and 'state' in e.values:
                self.planner = e.values
                if e.values.get('goal_id'):
                    self.acked.add(e.values['goal_id'])

    def spin_until(self, cond, deadline: float) -> bool:
        while time.monotonic() < deadline:
            if cond():
                return True
            self.executor.spin_once(timeout_sec=0.02)
        return cond()

    def send_goal(self, q, timeout: float = 20.0) -> str:
        """Publish goal `q` until the planner's status carries its id (as `flexarm goal`)."""
        from flexarm_msgs_py.convert import make_joint_state

        self._serial += 1
        gid = f'node-cpu-{os.getpid()}-{self._serial}'
        msg = make_joint_state([], 0, position=list(q))
        msg.header.frame_id = gid
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            self.goal_pub.publish(msg)
            if self.spin_until(lambda: gid in self.acked, min(end, time.monotonic() + 0.5)):
                return gid
        raise RuntimeError(f'mpc_planner never acknowledged goal {list(q)} '
                           f'within {timeout:g} s')

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()


def measure(obs: Observer, pids: dict[str, int], window: float, moving: bool) -> dict:
    """One window: CPU of each process, samples received, wall time."""
    goals = [Q1, Q0]
    turn = 0
    if moving:
        gid = obs.send_goal(goals[turn])
    s0, c0, t0 = obs.samples, {n: cpu_seconds(p) for n, p in pids.items()}, time.monotonic()
    end = t0 + window
    while time.monotonic() < end:
        obs.executor.spin_once(timeout_sec=0.02)
        if moving and obs.planner.get('goal_id') == gid and obs.planner.get('state') == 'reached':
            turn ^= 1
            gid = obs.send_goal(goals[turn])
    wall = time.monotonic() - t0
    cpu = {n: cpu_seconds(p) - c0[n] for n, p in pids.items()}
    n = max(1, obs.samples - s0)
    out = {'samples_per_s': (obs.samples - s0) / wall}
    for name, c in cpu.items():
        out[f'{name}_pct'] = 100.0 * c / wall
        out[f'{name}_us'] = 1e6 * c / n
    out['graph_pct'] = sum(100.0 * c / wall for c in cpu.values())
    out['graph_us'] = 1e6 * sum(cpu.values()) / n
    return out


def one_run(args, ctx, workdir: Path, k: int, tree: str | None = None) -> dict[str, dict]:
    """One graph run; `tree`: run the nodes from the source tree there (PYTHONPATH)."""
    from flexarm_nodes.runtime.launcher import ProcessGroup, composed_argv, node_argv

    obs = Observer(ctx)
    env = {'PYTHONPATH': tree} if tree else None
    try:
        with ProcessGroup(env_extra=env, log_dir=workdir / f'logs{k}') as group:
            pids = {}
            params = node_params()
            for name in LAYOUTS[args.layout]:
                if name == 'inner_cascade':
                    hosted = COMPOSED[args.layout]
                    argv = composed_argv({n: params[n] for n in hosted},
                                         workdir / f'cascade{k}.yaml')
                else:
                    argv = node_argv(name, params[name])
                pids[name] = group.start(name, argv).proc.pid
            if not obs.spin_until(lambda: obs.samples > 100 and bool(obs.planner),
                                  time.monotonic() + args.start_timeout):
                dead = [c.name for c in group.children if c.proc.poll() is not None]
                raise RuntimeError(f'graph did not come up within {args.start_timeout:g} s '
                                   f'(samples {obs.samples}, exited: {dead or "none"}; '
                                   f'logs in {workdir / f"logs{k}"})')
            obs.spin_until(lambda: False, time.monotonic() + args.settle)
            out = {}
            for phase in PHASES:
                out[phase] = measure(obs, pids, args.window, phase == 'moving')
                dead = [c.name for c in group.children if c.proc.poll() is not None]
                if dead:
                    raise RuntimeError(f'{", ".join(dead)} exited during the {phase} window '
                                       f'(logs in {workdir / f"logs{k}"})')
            return out
    finally:
        obs.close()


def table(runs: list[dict[str, dict]], procs: tuple[str, ...]) -> dict[str, dict]:
    med = {ph: {key: statistics.median(r[ph][key] for r in runs) for key in runs[0][ph]}
           for ph in PHASES}
    print(f'\nmedian of {len(runs)} runs')
    print(f'{"process":<22}' + ''.join(f'{ph + " µs/cycle":>18}{ph + " % core":>16}'
                                       for ph in PHASES))
    for name in (*procs, 'graph'):
        print(f'{name:<22}' + ''.join(f'{med[ph][name + "_us"]:>18.0f}'
                                      f'{med[ph][name + "_pct"]:>16.1f}' for ph in PHASES))
    print(f'{"samples/s":<22}' + ''.join(f'{med[ph]["samples_per_s"]:>18.1f}{"":>16}'
                                         for ph in PHASES))
    return med


def med_ratio(runs: list, base: list, phase: str, key: str) -> float:
    """median(this) / median(baseline) of one figure."""
    return statistics.median(r[phase][key] for r in runs) / max(
        1e-9, statistics.median(b[phase][key] for b in base))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--repeats', type=int, default=3, help='graph runs (median) [3]')
    ap.add_argument('--window', type=float, default=10.0, help='wall seconds per phase [10]')
    ap.add_argument('--settle', type=float, default=2.0,
                    help='wall seconds between the first samples and the idle window [2]')
    ap.add_argument('--start-timeout', type=float, default=60.0,
                    help='give up when the graph has not streamed after this [s]')
    ap.add_argument('--time-limit', type=float, default=600.0,
                    help='stop everything and exit 1 after this many wall seconds [600]')
    ap.add_argument('--layout', choices=sorted(LAYOUTS), default='split',
                    help='split: a process per node; composed: vibration_damping and '
                    'velocity_controller in one inner_cascade process [split]')
    ap.add_argument('--slow-rtf', type=float, default=20.0,
                    help='scale the graph\'s share of a core to a host whose in-process '
                    'tudora3 SimLoop runs at this real-time factor [20]')
    ap.add_argument('--keep', default='', metavar='DIR', help='keep node logs in DIR')
    ap.add_argument('--baseline', default='', metavar='TREE',
                    help='also run the graph from the source tree TREE (e.g. an export of the '
                    'commit before a change), interleaved run by run with this one, and '
                    'print the ratios this/baseline (same machine state)')
    args = ap.parse_args()
    procs = LAYOUTS[args.layout]
    for name, v in (('--repeats', args.repeats), ('--window', args.window),
                    ('--slow-rtf', args.slow_rtf),
                    ('--time-limit', args.time_limit)):
        if not v > 0:
            print(f'node_cpu: {name} {v}: must be > 0', file=sys.stderr)
            return 2

    import rclpy

    from flexarm_nodes.runtime.domain import acquire_domain_id, release_domain_id
    from flexarm_nodes.runtime.env import apply_ros_defaults

    def on_signal(signum, _frame):
        raise TimeLimit() if signum == signal.SIGALRM else KeyboardInterrupt()

    signal.signal(signal.SIGALRM, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    signal.setitimer(signal.ITIMER_REAL, args.time_limit)
    apply_ros_defaults()
    did = acquire_domain_id()
    os.environ['ROS_DOMAIN_ID'] = str(did)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=['node_cpu'])
    runs: list = []
    base: list = []
    host: list[float] = []
    try:
        with tempfile.TemporaryDirectory(prefix='bench_node_cpu_') as tmp_dir:
            work = Path(args.keep or tmp_dir)
            for k in range(args.repeats):
                order = [('this', None, runs)]
                if args.baseline:
                    order.append(('baseline', args.baseline, base))
                    order = order if k % 2 else order[::-1]
                host.append(host_rtf())
                for label, tree, into in order:
                    r = one_run(args, ctx, work, len(runs) + len(base), tree)
                    into.append(r)
                    print(f'run {k} {label}: ' + '  '.join(
                        f'{ph}: graph {r[ph]["graph_pct"]:.1f} % '
                        f'({r[ph]["samples_per_s"]:.0f} samples/s; '
                        + ' '.join(f'{SHORT[n]} {r[ph][n + "_us"]:.0f}' for n in procs)
                        + ' µs)' for ph in PHASES), flush=True)
    except TimeLimit:
        print(f'node_cpu: --time-limit {args.time_limit:g} s passed after '
              f'{len(runs) + len(base)} runs; every node stopped', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print('node_cpu: interrupted; every node stopped', file=sys.stderr)
        return 130
    except RuntimeError as err:
        print(f'node_cpu: {err}', file=sys.stderr)
        return 1
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        if ctx.ok():
            rclpy.shutdown(context=ctx)
        release_domain_id(did)
    if base:
        print(f'\nbaseline ({args.baseline})', end='')
        bmed = table(base, procs)
        print('\nratio this/baseline (µs per cycle)')
        for name in (*procs, 'graph'):
            print(f'{name:<22}' + ''.join(
                f'{med_ratio(runs, base, ph, name + "_us"):>18.2f}' for ph in PHASES))
        print(f'baseline: graph_core_pct={bmed["idle"]["graph_pct"]:.1f}/'
              f'{bmed["moving"]["graph_pct"]:.1f}')
        print('\nthis tree', end='')
    med = table(runs, procs)
    load = os.getloadavg()[0]
    print(f'load average (1 min) at the end: {load:.1f}')

    def pair(key: str, fmt: str) -> str:
        return '/'.join(format(med[ph][key], fmt) for ph in PHASES)

    rtf = statistics.median(host)
    simloop_us = 1e6 * PERIOD_S / rtf
    cycles = '/'.join(f'{med[ph]["graph_us"] / simloop_us:.1f}' for ph in PHASES)
    slow = '/'.join(f'{med[ph]["graph_us"] * 1e-6 / PERIOD_S * rtf / args.slow_rtf * 100:.0f}'
                    for ph in PHASES)
    print(f'host: in-process tudora3 SimLoop rtf {rtf:.1f} (runs: '
          + ' '.join(f'{h:.1f}' for h in host) + f'), {simloop_us:.0f} µs per 500 Hz cycle; '
          f'the graph costs {cycles} SimLoop cycles per cycle; on a host at rtf '
          f'{args.slow_rtf:g}: {slow} % of a core (idle/moving)')
    print(f'graph_core_pct={pair("graph_pct", ".1f")} '
          + ' '.join(f'{SHORT[n]}_us={pair(n + "_us", ".0f")}' for n in procs)
          + f' samples_per_s={pair("samples_per_s", ".0f")} (idle/moving) host_rtf={rtf:.1f}'
          f' graph_simloop_cycles={cycles} slow_host_pct={slow}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
