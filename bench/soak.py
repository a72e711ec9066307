"""Soak: random valid goals in realtime with faults injected, watched by an independent observer.

The tudora3 graph in `realtime` as a user runs it (plant_sim, velocity_controller,
vibration_damping with law strain_feedback and the [EAMPC] Table 1 gains, mpc_planner; one
process each, start q = [-1.5708, -0.7854, 1.5708]) gets --goals random goals (seeded by
--seed) inside the planner's box limits, in a sensible workspace: each joint moves 0.3–1.5 rad
per goal and stays inside WORKSPACE (q2 well away from its bounds). Each goal is sent the way
`flexarm goal` sends it (resent until the planner's status acknowledges its id) and followed
until reached (max |q − goal| ≤ --tol) or --goal-timeout; then the arm is let come to rest.

Every --fault-every goals a fault is injected mid-move (once the largest joint move is 30 %
done), rotating through FAULTS: SIGKILL of velocity_controller, of vibration_damping, of
mpc_planner (each restarted; after the planner's restart the active goal is sent again), a CPU
hog (two `python -c "while True: pass"` for --hog-s, killed by PID) and a disturbance pulse
(geometry_msgs/WrenchStamped on `disturbance`, --pulse-n newtons on the forearm for the plant's
disturbance_duration).

Measured by the bench's own observer (bench/soak_harness.py) from joint_states: per goal
reached?, wall time from acknowledgement to reached, peak |q̇|, the fault; over the run the peak
|q̇| against the physical joint velocity limit (the robot file's `limits.velocity`), and the
growth of the summed RSS of the node processes that ran the whole time (first vs last sample;
a restarted node is excluded from the sum, its own growth since its restart is listed).
Everything the bench starts is stopped at the end, on Ctrl-C/SIGTERM, on an error and before
--time-limit (waits end 30 s before it, a SIGALRM backstop fires 15 s before it; stopping takes
at most 15 s). Node logs, every status message, the planner's events, per-goal results
(goals.json), exit codes and a joint trace go to --out. Exit code 0 when every goal was
reached and the peak stayed below the limit, else 1.

Last line: ``goals=<n> reached=<r> max_speed_ratio=<peak |q̇| / limit> faults=<f>
rss_growth_mb=<m>``.

    .venv/bin/python bench/soak.py [--goals 20] [--seed 1] [--fault-every 3]
        [--time-limit 1200] [--start-timeout 300] [--goal-timeout 60] [--out DIR]
        [--damping-law strain_feedback|off] [--record damping_velocity ...]

--record adds streams (damping_velocity ξ, velocity_reference μ, motor_effort, strain) to
<out>/streams.csv for diagnosis; --damping-law off runs the same goals without vibration
damping, for comparison.

The planner builds its MPC before it answers (about 25 s of CPU; minutes of wall time on a
loaded machine), hence --start-timeout, which also bounds the wait for a restarted planner.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import signal
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from flexarm_nodes.planning.goal import validate_goal
from flexarm_nodes.planning.settings import MpcSettings
from flexarm_nodes.runtime import shm
from flexarm_nodes.runtime.domain import acquire_domain_id, release_domain_id
from flexarm_nodes.runtime.env import apply_ros_defaults

sys.path.insert(0, str(Path(__file__).resolve().parent))
from soak_harness import (  # noqa: E402  (bench/ sibling)
    NODES,
    Q0,
    Graph,
    Observer,
    TimeLimit,
    node_params,
    physical_velocity_limits,
    rss_mb,
)
from timing import BenchTimeout, arm_time_limit  # noqa: E402  (bench/ sibling)

JOINTS = ('joint1', 'joint2', 'joint3')
WORKSPACE = ((-2.6, 2.6), (-2.4, 0.0), (-2.2, 2.2))   # rad, inside MpcSettings' x_min/x_max
MOVE = (0.3, 1.5)                                      # rad per joint per goal
FAULTS = ('kill velocity_controller', 'kill vibration_damping', 'kill mpc_planner',
          'cpu hog', 'disturbance pulse')
PULSE_LINK = 'forearm'
MID_MOVE = 0.3                 # inject once this fraction of the largest joint move is done
STOP_S = 15.0                  # stopping every process takes at most this (3 x 5 s grace)


@dataclass
class GoalResult:
    index: int
    goal: list[float]
    fault: str = ''
    reached: bool = False
    time_s: float = float('nan')
    peak_speed: float = 0.0
    peak_t: float = 0.0
    t_sim: tuple[float, float] = (0.0, 0.0)      # the goal's window [s, observer sim time]
    plant: dict = field(default_factory=dict)     # plant status counters' change over the goal
    resends: int = 0
    note: str = ''
    events: list[str] = field(default_factory=list)


def random_goals(n: int, seed: int, q0=Q0) -> list[list[float]]:
    """n goals, each joint moving MOVE[0]..MOVE[1] rad from the previous goal, inside
    WORKSPACE and accepted by the planner's own goal check."""
    rng = np.random.default_rng(seed)
    settings = MpcSettings()
    goals, q = [], list(q0)
    for _ in range(n):
        nxt = []
        for j, (lo, hi) in enumerate(WORKSPACE):
            room = {+1: hi - q[j], -1: q[j] - lo}
            signs = [s for s, r in room.items() if r >= MOVE[0]]
            s = int(rng.choice(signs))
            nxt.append(round(q[j] + s * rng.uniform(MOVE[0], min(MOVE[1], room[s])), 4))
        validate_goal(nxt, settings, JOINTS)      # raises GoalRejected: a bug here, not input
        goals.append(nxt)
        q = nxt
    return goals


class Soak:
    def __init__(self, args, graph: Graph, obs: Observer) -> None:
        self.args, self.graph, self.obs = args, graph, obs
        self.rss_first: dict[str, tuple[int, float]] = {}   # name -> (pid, MB) at its first
        self.rss_last: dict[str, tuple[int, float]] = {}
        self.restarted: set[str] = set()
        self.faults = 0
        self.results: list[GoalResult] = []

    # ------------------------------------------------------------ RSS
    def sample_rss(self) -> None:
        for name, pid in self.graph.pids().items():
            mb = rss_mb(pid)
            if mb is None:
                continue
            if self.rss_first.get(name, (None,))[0] != pid:
                self.rss_first[name] = (pid, mb)        # a (re)started node starts afresh
            self.rss_last[name] = (pid, mb)

    def rss_growth(self) -> float:
        keep = [n for n in NODES if n not in self.restarted and n in self.rss_last]
        return sum(self.rss_last[n][1] - self.rss_first[n][1] for n in keep)

    # ------------------------------------------------------------ one goal
    def run_goal(self, r: GoalResult, fault: str) -> None:
        a, obs = self.args, self.obs
        start_q = list(obs.q)
        obs.window_peak = (0.0, obs.t_sim)
        t_start = obs.t_sim
        obs.phase = f'goal {r.index}'
        before = dict(obs.plant_status)
        t0 = time.monotonic()
        gid = obs.send_goal(r.goal, f'g{r.index}', timeout=min(60.0, a.goal_timeout))
        if gid is None:
            r.note = 'planner never acknowledged the goal'
            return
        r.events.append(f'ack {time.monotonic() - t0:.2f}s')
        t_ack = time.monotonic()
        end = t_ack + a.goal_timeout
        if fault:
            end = self.inject(r, fault, start_q, end)
        left = max(0.0, end - time.monotonic())
        r.reached = obs.wait(lambda: obs.distance(r.goal) <= a.tol, left)
        if r.reached:
            r.time_s = time.monotonic() - t_ack
        else:
            r.note = (r.note + '; ' if r.note else '') + \
                f'not reached in {a.goal_timeout:g} s: max |q-goal| {obs.distance(r.goal):.3f}'
        obs.wait(obs.resting, 5.0)
        r.peak_speed, r.peak_t = obs.window_peak
        r.t_sim = (t_start, obs.t_sim)
        r.plant = counter_change(before, obs.plant_status)

    def inject(self, r: GoalResult, fault: str, start_q, end: float) -> float:
        """Inject `fault` once the move is under way; returns the goal's (new) deadline."""
        a, obs, graph = self.args, self.obs, self.graph
        move = np.abs(np.asarray(r.goal) - np.asarray(start_q))
        j = int(np.argmax(move))
        if not obs.wait(lambda: abs(obs.q[j] - start_q[j]) >= MID_MOVE * move[j],
                        max(0.0, end - time.monotonic())):
            r.note = 'the move never got under way; fault not injected'
            return end
        r.fault = fault
        self.faults += 1
        t_f = time.monotonic()
        if fault.startswith('kill '):
            name = fault.split()[1]
            graph.kill(name)
            self.restarted.add(name)
            if name != 'vibration_damping':
                obs.wait(obs.resting, 10.0)        # the arm brakes (controller) / stops (planner)
                r.events.append(f'rest {time.monotonic() - t_f:.2f}s' if obs.resting()
                                else 'not at rest in 10 s')
            graph.start(name)
            if name == 'velocity_controller':        # answering again = the plant's gate
                t_r = time.monotonic()
                back = obs.wait(lambda: obs.plant_status.get('commands_absent') == 'false',
                                max(0.0, end - time.monotonic()))
                r.events.append(f'answering {time.monotonic() - t_r:.1f}s after restart'
                                if back else 'the restarted controller never answered')
            if name == 'mpc_planner':               # a restarted planner has no goal
                gid = obs.send_goal(r.goal, f'g{r.index}r', timeout=a.start_timeout)
                r.resends += 1
                r.events.append(f'resent, ack {time.monotonic() - t_f:.1f}s' if gid
                                else 'the restarted planner never acknowledged the goal')
                end = time.monotonic() + a.goal_timeout
        elif fault == 'cpu hog':
            hogs = graph.start_hogs(2)
            try:
                obs.watch(a.hog_s)
            finally:
                graph.kill_hogs(hogs)
        elif fault == 'disturbance pulse':
            if not obs.pulse(PULSE_LINK, (0.0, 0.0, a.pulse_n)):
                r.events.append('no plant subscribed to disturbance')
        return end

    # ------------------------------------------------------------ the run
    def run(self, goals: list[list[float]]) -> None:
        """Every goal in turn; results accumulate in self.results (also when interrupted)."""
        self.sample_rss()
        for i, g in enumerate(goals, 1):
            fault = FAULTS[(i // self.args.fault_every - 1) % len(FAULTS)] \
                if self.args.fault_every > 0 and i % self.args.fault_every == 0 else ''
            r = GoalResult(i, g)
            self.results.append(r)
            try:
                self.run_goal(r, fault)
            except BaseException:
                r.note = (r.note + '; ' if r.note else '') + 'interrupted'
                print(row(r), flush=True)
                raise
            self.sample_rss()
            dead = self.graph.dead()
            if dead:
                r.note = (r.note + '; ' if r.note else '') + f'died: {", ".join(dead)}'
            print(row(r), flush=True)


COUNTERS = ('stale_events', 'overruns', 'skipped_samples', 'command_waits')


def counter_change(before: dict, after: dict) -> dict:
    """Change of the plant's status counters (COUNTERS) between two status samples."""
    out = {}
    for k in COUNTERS:
        try:
            out[k] = int(after[k]) - int(before.get(k, 0))
        except (KeyError, ValueError):
            pass
    return out


def row(r: GoalResult) -> str:
    goal = '[' + ', '.join(f'{v:+.3f}' for v in r.goal) + ']'
    t = f'{r.time_s:6.1f}' if r.reached else '     -'
    plant = '/'.join(str(r.plant.get(k, '?')) for k in COUNTERS)
    extra = '; '.join(x for x in (', '.join(r.events), r.note) if x)
    return (f'{r.index:3d}  {goal:26s} {"yes" if r.reached else "NO ":3s}  {t}  '
            f'{r.peak_speed:6.3f} {r.peak_t:8.2f}  {plant:15s} {r.fault or "-":24s} {extra}')


HEADER = (f'{"#":>3s}  {"goal [rad]":26s} {"ok":3s}  {"t [s]":>6s}  {"|q̇|max":>6s} '
          f'{"at t_sim":>8s}  {"plant st/ov/sk/cw":15s} {"fault":24s} notes')


def start_graph(graph: Graph, obs: Observer, timeout: float) -> None:
    for name in NODES:
        graph.start(name)
    if not obs.wait(lambda: obs.n > 500 and bool(obs.plant_status), timeout):
        raise RuntimeError(f'no joint_states from plant_sim within {timeout:g} s')
    # the planner is ready when it answers: a first goal at the start configuration
    t0 = time.monotonic()
    if obs.send_goal(Q0, 'warmup', timeout=timeout) is None:
        raise RuntimeError(f'mpc_planner did not acknowledge a goal within {timeout:g} s')
    print(f'graph up; the planner answered after {time.monotonic() - t0:.0f} s more',
          flush=True)
    obs.wait(obs.resting, 10.0)


def summary(soak: Soak, results: list[GoalResult], obs: Observer, limits) -> list[str]:
    peak, joint, t, phase = obs.run_peak
    lim = limits[joint] if joint >= 0 else max(limits)
    ratio = peak / lim
    reached = sum(r.reached for r in results)
    ps = obs.plant_status
    lines = [
        f'peak |q̇| over the run {peak:.3f} rad/s (joint{joint + 1}, t_sim {t:.2f} s, {phase}); '
        f'physical limit {lim:g} rad/s (robot file limits.velocity)',
        f'observer: {obs.n} joint_states received of the plant\'s {ps.get("samples", "?")} '
        f'samples; plant: real_time_factor {ps.get("real_time_factor", "?")}, overruns '
        f'{ps.get("overruns", "?")}, skipped_samples {ps.get("skipped_samples", "?")}, '
        f'stale_events {ps.get("stale_events", "?")}, disturbances {ps.get("disturbances", "?")}',
        'RSS [MB] first -> last sample (since the process started):',
    ]
    for name in NODES:
        if name in soak.rss_last:
            (_, a), (_, b) = soak.rss_first[name], soak.rss_last[name]
            tag = 'restarted, excluded' if name in soak.restarted else 'whole run'
            lines.append(f'  {name:20s} {a:7.1f} -> {b:7.1f}  ({b - a:+.1f}; {tag})')
    lines.append(f'goals={len(results)} reached={reached} max_speed_ratio={ratio:.3f} '
                 f'faults={soak.faults} rss_growth_mb={soak.rss_growth():.1f}')
    return lines


def parse(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--goals', type=int, default=20, help='random goals to send (default 20)')
    ap.add_argument('--seed', type=int, default=1, help='goal generator seed (default 1)')
    ap.add_argument('--fault-every', type=int, default=3, metavar='K',
                    help='inject a fault during every K-th goal (0: none; default 3)')
    ap.add_argument('--time-limit', type=float, default=1200.0, metavar='S',
                    help='stop everything after S wall seconds (default 1200)')
    ap.add_argument('--start-timeout', type=float, default=300.0, metavar='S',
                    help='wait this long for the graph, and for a (re)started planner, to '
                    'answer (default 300: the planner builds its MPC first)')
    ap.add_argument('--goal-timeout', type=float, default=60.0, metavar='S',
                    help='give up on a goal after S s from its acknowledgement (default 60)')
    ap.add_argument('--tol', type=float, default=0.02, metavar='RAD',
                    help='reached when max |q - goal| <= RAD (default 0.02)')
    ap.add_argument('--hog-s', type=float, default=4.0, help='CPU hog duration [s] (4)')
    ap.add_argument('--pulse-n', type=float, default=5.0, help='disturbance force [N] (5)')
    ap.add_argument('--damping-law', choices=('strain_feedback', 'off'),
                    default='strain_feedback', help="vibration_damping's law (default "
                    "strain_feedback with the [EAMPC] Table 1 gains; 'off' for a comparison)")
    ap.add_argument('--record', action='append', default=[],
                    choices=tuple(Observer.RECORDABLE),
                    help='also write this stream to <out>/streams.csv (repeatable; for '
                    'diagnosis: it loads the observer)')
    ap.add_argument('--out', type=Path, default=None, metavar='DIR',
                    help='logs, planner events, joint trace (default: a new temp dir)')
    args = ap.parse_args(argv)
    for name, low in (('goals', 1), ('fault_every', 0)):
        if getattr(args, name) < low:
            ap.error(f'--{name.replace("_", "-")} {getattr(args, name)}: must be >= {low}')
    for name in ('time_limit', 'start_timeout', 'goal_timeout', 'tol', 'hog_s'):
        v = getattr(args, name)
        if not (v > 0 and np.isfinite(v)):
            ap.error(f'--{name.replace("_", "-")} {v}: must be a positive number')
    return args


def _terminated(signum, frame):
    raise KeyboardInterrupt(f'signal {signum}')


def main(argv=None) -> int:
    args = parse(argv)
    # waits end at `deadline`; SIGALRM is the backstop for anything else that hangs; both
    # leave time to stop every process before --time-limit
    deadline = time.monotonic() + max(1.0, args.time_limit - 2 * STOP_S)
    arm_time_limit(max(1.0, args.time_limit - STOP_S), Path(__file__).name)
    out = args.out or Path(tempfile.mkdtemp(prefix='flexarm_soak_'))
    out.mkdir(parents=True, exist_ok=True)
    signal.signal(signal.SIGTERM, _terminated)
    limits = physical_velocity_limits()
    goals = random_goals(args.goals, args.seed)
    print(f'load average at start: {" ".join(f"{v:.2f}" for v in os.getloadavg())} '
          f'({os.cpu_count()} CPUs); logs in {out}', flush=True)
    print(f'{args.goals} goals (seed {args.seed}), a fault every {args.fault_every}, '
          f'time limit {args.time_limit:g} s, damping law {args.damping_law}; physical '
          f'velocity limits {limits} rad/s')

    apply_ros_defaults()
    domain = acquire_domain_id()
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    shm_before = shm.snapshot()
    import rclpy

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    graph = Graph(out / 'logs', node_params(damping_law=args.damping_law))
    obs = soak = None
    code = 1
    try:
        obs = Observer(ctx, deadline, out, tuple(args.record))
        soak = Soak(args, graph, obs)
        start_graph(graph, obs, args.start_timeout)
        print(HEADER)
        soak.run(goals)
        code = 0
    except (TimeLimit, BenchTimeout):
        print(f'time limit {args.time_limit:g} s reached: stopping', flush=True)
    except KeyboardInterrupt as err:
        print(f'interrupted ({err or "Ctrl-C"}): stopping', flush=True)
    except RuntimeError as err:
        print(f'soak: {err}', flush=True)
    finally:
        signal.alarm(0)
        codes = graph.stop()
        (out / 'exit_codes.json').write_text(json.dumps(codes, indent=1))
        if soak is not None:
            (out / 'goals.json').write_text(json.dumps(
                [dataclasses.asdict(r) for r in soak.results], indent=1))
        if obs is not None:
            (out / 'planner_events.json').write_text(json.dumps(obs.planner_events, indent=1))
            obs.close()
        if ctx.ok():
            rclpy.shutdown(context=ctx)
        shm.cleanup(shm_before)
        release_domain_id(domain)
    if soak is not None:
        for line in summary(soak, soak.results, obs, limits):
            print(line)
        if code == 0:
            ok = all(r.reached for r in soak.results) and obs.run_peak[0] < min(limits)
            code = 0 if ok else 1
    return code


if __name__ == '__main__':
    sys.exit(main())
