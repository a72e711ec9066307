"""Inner-cascade benchmark: core step costs, the cascade over DDS in realtime, lockstep speed.

1. µs per step of each core, in-process (median of --repeats timings of --steps calls):
   PI velocity loop (3 joints), the velocity_controller core step (watchdogs + shaper + PI),
   strain_feedback, pzt_velocity, lqr_hybrid (6 modes) and the Kalman filter update
   (fem_link, 6 modes, strain + accel, disturbance state), with the covariance recursion
   and with the steady-state gain frozen (what a running estimator uses after ~3 s).
2. plant_sim (fem_link, realtime, sensors at R Hz) + estimator + vibration_damping
   (lqr_hybrid) + velocity_controller over DDS (loopback) for --duration s, in three
   layouts: a process per node; the three cascade nodes composed in one `inner_cascade`
   process (one executor); and `split`: estimator + vibration_damping composed (the PZT
   chain), velocity_controller in its own process (the torque path). The graph's nodes run
   with `thread_priority` --priority (SCHED_FIFO; 0 = normal scheduling), the probe at
   --priority − 10. The probe records the receive time of
   every joint_states(t_k), motor_effort(t_k), tip_accel(t_k) and pzt_voltage(t_k):
   - sensor-to-torque latency = motor_effort(t_k) − joint_states(t_k) receive times;
   - sensor-to-PZT latency (estimator → damping chain) = pzt_voltage(t_k) − tip_accel(t_k);
   - a cycle is late when its torque (or voltage) was not received within one sensor period
     of its sensor sample (the plant then holds the previous command), or never.
   The first second (start-up) is not counted. The plant's own count is printed too (its
   status, sim/deadlines.py: answers later than one period after the sample went out, or
   none; the plant's own callback delay is in it, the probe's is not).
   Run at 500 Hz (--rt-repeats times; median and range) and (unless --no-1khz) 1000 Hz
   once. Measured first in the same run: the machine's timer floor (bench/timer_floor.py: how
   late a SCHED_FIFO thread on each CPU wakes from a 0.5 ms periodic sleep, nothing else
   running) and a baseline graph of plant_sim + velocity_controller only. Every graph runs
   with flexarm's Fast DDS profile (config/fastdds/writer_timing.xml: reliable writers
   heartbeat every 50 ms); for the split layout each 500 Hz run is followed by one with Fast
   DDS's own writer timing (a profile with its default 3 s heartbeat), the A/B (unless
   --no-dds-baseline).
3. The same graph in lockstep (plant waits for motor_effort and pzt_voltage of every step;
   velocity_controller waits for damping_velocity): simulated steps per wall second.

Last line (500 Hz runs, medians over the repeats): ``rate_hz=500 late_pct=<p>
latency_p99_ms=<l> lockstep_steps_per_s=<s> pzt_late_pct=<p> plant_late_pct=<p>
plant_pzt_late_pct=<p> latency_p50_ms=<l>`` for the split layout, then the same keys
prefixed ``processes_`` and ``composed_`` for the others, then
``fastdds_default_plant_late_pct`` and ``fastdds_default_plant_pzt_late_pct`` (split, Fast
DDS's writer timing); late_pct and
pzt_late_pct are the probe's late-cycle percentages (torque, PZT), plant_late_pct and
plant_pzt_late_pct the plant's own count, latency_p99_ms / latency_p50_ms the sensor-to-torque
p99 / p50.

    .venv/bin/python bench/cascade.py [--duration 10] [--repeats 5] [--rt-repeats 3]
        [--no-1khz] [--no-dds-baseline] [--layout split|processes|composed] [--priority 50]
"""
from __future__ import annotations

import argparse
import contextlib
import dataclasses
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from flexarm_nodes.runtime.domain import acquire_domain_id, release_domain_id
from flexarm_nodes.runtime.env import FASTDDS_PROFILE_VARS, apply_ros_defaults
from flexarm_nodes.runtime.launcher import ProcessGroup, composed_argv, node_argv

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timer_floor import describe, measure_floor  # noqa: E402  (bench/ sibling module)
from timing import arm_time_limit, time_call  # noqa: E402

ROBOT = 'fem_link'
MODEL = {'robot': ROBOT, 'n_modes': 6}
LAYOUTS = {'processes': 'a process per node',
           'composed': 'one inner_cascade process (three nodes, one executor)',
           'split': 'estimator + vibration_damping in one inner_cascade process, '
                    'velocity_controller in its own'}
HEADLINE = 'split'        # the layout whose figures the last line gives without a prefix


# ------------------------------------------------------------------ 1. cores
def bench_cores(steps: int, repeats: int) -> dict[str, float]:
    from flexarm_nodes.control.cascade import LawSettings, build_law
    from flexarm_nodes.control.damping import DampingInput
    from flexarm_nodes.control.limits import JointLimits
    from flexarm_nodes.control.pi import PIVelocityLoop
    from flexarm_nodes.control.velocity_loop import VelocityController
    from flexarm_nodes.estimation.estimator import EstimatorSettings, ModalEstimator
    from flexarm_nodes.models.registry import build_plant

    rng = np.random.default_rng(0)
    pi = PIVelocityLoop([2.0] * 3, [20.0] * 3, [50.0] * 3)
    v = rng.normal(size=3)
    ctl = VelocityController(('a', 'b', 'c'), PIVelocityLoop([2.0] * 3, [20.0] * 3, [50.0] * 3),
                             JointLimits.build(3, -3, 3, 2, 10))
    ctl.set_reference(0.0, np.array([0.1, 0.2, 0.3]))
    ctl.set_damping(0.0, np.array([0.01, 0.0, 0.0]))
    fem = build_plant(ROBOT)
    lm = fem.linearize()
    est_s = EstimatorSettings(n_modes=6, torque_input='unknown', strain_noise_std=0.05,
                              accel_noise_std=0.02, disturbance_rate_std=0.5)
    sf = build_law(LawSettings(law='strain_feedback', strain_gains=(0.001,)), lm, 1)
    pz = build_law(LawSettings(law='pzt_velocity', pzt_gains=(-0.02,)), lm, 1)
    lq = build_law(LawSettings(law='lqr_hybrid', lqr_q0=1e10, estimator=est_s), lm, 1)
    est = ModalEstimator(lm, est_s)
    est_full = ModalEstimator(lm, est_s)
    est_full.kf.settings = dataclasses.replace(est_full.kf.settings, steady_state_tol=0.0)
    for _ in range(3000):        # past the covariance transient: the gain is frozen
        est.step(np.array([3.0]), np.array([0.0, 0.3, 0.0]), pzt=np.zeros(1))
    if est.kf.steady_since is None:
        raise RuntimeError('the Kalman gain did not converge in 3000 steps')
    strain = np.array([3.0])
    acc = np.array([0.0, 0.3, 0.0])
    x = rng.normal(size=12) * 1e-4
    f = np.array([0.01])
    return {
        'PI velocity loop (3 joints)': time_call(lambda: pi.update(v, v * 0.9, 0.002),
                                                 steps, repeats),
        'velocity_controller core step (3 joints)': time_call(
            lambda: ctl.step(0.001, 0.002, v, v), steps, repeats),
        'strain_feedback step': time_call(
            lambda: sf.step(0.0, 0.002, DampingInput(strain=strain)), steps, repeats),
        'pzt_velocity step': time_call(
            lambda: pz.step(0.0, 0.002, DampingInput(strain=strain)), steps, repeats),
        'lqr_hybrid step (6 modes)': time_call(
            lambda: lq.step(0.0, 0.002, DampingInput(modal_state=x, disturbance=f)),
            steps, repeats),
        'Kalman filter update, covariance recursion (6 modes + 1 disturbance)': time_call(
            lambda: est_full.step(strain, acc, pzt=np.zeros(1)), steps, repeats),
        'Kalman filter update, frozen steady-state gain': time_call(
            lambda: est.step(strain, acc, pzt=np.zeros(1)), steps, repeats),
    }


# ------------------------------------------------------------------ 2./3. graph
class Probe:
    """Receive times per stamp of the cascade's streams."""

    KEYS = ('joint_states', 'motor_effort', 'tip_accel', 'pzt_voltage')

    def __init__(self) -> None:
        import rclpy
        from rclpy.experimental import EventsExecutor

        from flexarm_msgs_py.cdr import header_stamp_ns
        from flexarm_msgs_py.convert import read_status
        from flexarm_msgs_py.qos import topic_qos
        from flexarm_msgs_py.topics import topic

        self.node = rclpy.create_node('cascade_bench', namespace='/flexarm')
        self.recv: dict[str, dict[int, int]] = {k: {} for k in self.KEYS}
        self.min_stamp = 0      # samples stamped earlier are a previous run's stragglers
        for key in self.KEYS:
            spec = topic(key)

            def cb(data, key=key):      # serialized: only the stamp is read (a cheap probe)
                t = time.monotonic_ns()
                stamp = header_stamp_ns(data)
                if stamp >= self.min_stamp:
                    self.recv[key].setdefault(stamp, t)
            self.node.create_subscription(spec.msg_class(), spec.name, cb, topic_qos(key),
                                          raw=True)
        self.plant_status: dict[str, str] = {}

        def on_status(msg):
            for entry in read_status(msg):
                if entry.name == 'plant_sim':
                    self.plant_status = dict(entry.values)
        st = topic('status')
        self.node.create_subscription(st.msg_class(), st.name, on_status, topic_qos('status'))
        self.ex = EventsExecutor()
        self.ex.add_node(self.node)

    def spin_until(self, cond, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if cond():
                return True
            self.ex.spin_once(timeout_sec=0.01)
        return cond()

    def clear(self, min_stamp: int = 0) -> None:
        for d in self.recv.values():
            d.clear()
        self.plant_status = {}
        self.min_stamp = min_stamp

    def close(self) -> None:
        self.ex.shutdown()
        self.node.destroy_node()


def start_graph(group: ProcessGroup, probe: Probe, rate: float, mode: str,
                duration: float, full: bool = True, layout: str = 'processes',
                priority: int = 0) -> None:
    """full=False: the baseline graph, plant_sim + velocity_controller only. layout: one of
    LAYOUTS ('processes', 'composed', 'split')."""
    lock = mode == 'lockstep'
    est = {**MODEL, 'torque_input': 'known', 'strain_noise_std': 0.05,
           'accel_noise_std': 0.02, 'lockstep': lock, 'sensor_period': 1.0 / rate}
    plant = {'robot': ROBOT, 'clock_mode': mode, 'sensor_rate': rate,
             'internal_rate': max(2000.0, rate), 'marker_rate': 0.0, 'status_period': 1.0,
             'stop_after': duration, 'command_timeout': 0.0, 'thread_priority': priority}
    if lock:
        plant['lockstep_inputs'] = ['motor_effort', 'pzt_voltage']
    else:
        plant['wait_for_subscribers'] = 2 if full else 0   # readers on every sensor topic
        plant['wait_for_commands'] = full     # and the cascade's commands connected at t = 0
    nodes = {}
    if full:
        nodes['estimator'] = est
        nodes['vibration_damping'] = {**MODEL, 'law': 'lqr_hybrid', 'lqr_q0': 1e10,
                                      'sensor_period': 1.0 / rate}
    nodes['velocity_controller'] = {'robot': ROBOT, 'lockstep': lock,
                                    'wait_for_damping': lock and full, 'nominal_dt': 1.0 / rate}
    together = {'composed': set(nodes), 'split': {'estimator', 'vibration_damping'}}.get(
        layout, set()) & set(nodes)
    if len(together) < 2:
        together = set()          # the baseline graph: nothing to compose
    if together:
        group.start('inner_cascade', composed_argv(
            {n: p for n, p in nodes.items() if n in together},
            Path(group.log_dir or tempfile.gettempdir()) / 'inner_cascade.yaml',
            {'thread_priority': priority}))
    for name, params in nodes.items():
        if name not in together:
            group.start(name, node_argv(name, {**params, 'thread_priority': priority}))
    names = [probe.node.resolve_topic_name(t) for t in
             (('motor_effort', 'pzt_voltage', 'estimate', 'damping_velocity') if full
              else ('motor_effort',))]
    if not probe.spin_until(lambda: all(probe.node.count_publishers(n) > 0 for n in names), 60):
        raise RuntimeError('cascade nodes did not come up within 60 s')
    group.start('plant_sim', node_argv('plant_sim', plant))


def latencies(probe: Probe, src: str, dst: str, period_ns: int, t_from_ns: int):
    """(expected cycles, late %, missing, p50 ms, p99 ms). Expected cycles span the sample
    grid between the first and last received sensor stamp; a cycle whose sample the probe
    never received (the plant skipped it in a realtime overrun, or the probe fell behind) or
    whose command came later than one period (or never) is late."""
    stamps = sorted(s for s in probe.recv[src] if s >= t_from_ns)
    if not stamps:
        return 0, 100.0, 0, float('nan'), float('nan')
    expected = (stamps[-1] - stamps[0]) // period_ns + 1
    skipped = expected - len(stamps)
    lat, late = [], skipped
    for s in stamps:
        r = probe.recv[dst].get(s)
        if r is None:
            late += 1
            continue
        d = r - probe.recv[src][s]
        lat.append(d / 1e6)
        if d > period_ns:
            late += 1
    if not lat:
        return expected, 100.0, skipped, float('nan'), float('nan')
    return expected, 100.0 * late / expected, skipped, float(np.percentile(lat, 50)), \
        float(np.percentile(lat, 99))


def process_cpu_s(pid: int) -> float:
    """CPU seconds (user + system) process `pid` has used so far."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def run_realtime(probe: Probe, rate: float, duration: float, log_dir: str,
                 full: bool = True, layout: str = 'processes', priority: int = 0) -> dict:
    probe.clear(min_stamp=time.time_ns())     # realtime stamps: the plant's start time + t_k
    with ProcessGroup(log_dir=log_dir) as group:
        start_graph(group, probe, rate, 'realtime', duration, full, layout, priority)
        period = int(round(1e9 / rate))
        span = int(duration * 1e9) - 2 * period     # realtime stamps: start time + t_k

        def spanned(s):
            js = probe.recv['joint_states']
            return bool(js) and max(js) - min(js) >= s
        probe.spin_until(lambda: spanned(int(1e9)), duration + 60)    # past start-up
        pids = {c.name: c.proc.pid for c in group.children}
        cpu0 = {n: process_cpu_s(p) for n, p in pids.items()}
        w0 = time.monotonic()
        ok = probe.spin_until(lambda: spanned(span), duration + 60)
        wall = time.monotonic() - w0
        cpu = {n: 100.0 * (process_cpu_s(p) - cpu0[n]) / wall for n, p in pids.items()}
        probe.spin_until(lambda: False, 0.3)
        group.stop()
    skip = min(probe.recv['joint_states'], default=0) + int(1e9)   # first second: start-up
    n, late_t, skipped, p50_t, p99_t = latencies(probe, 'joint_states', 'motor_effort',
                                                 period, skip)
    _, late_v, _, p50_v, p99_v = latencies(probe, 'tip_accel', 'pzt_voltage', period, skip)
    ps = probe.plant_status
    return dict(ok=ok, samples=n, skipped=skipped,
                plant_skipped=ps.get('skipped_samples', '?'), late_torque=late_t, p50_torque=p50_t,
                p99_torque=p99_t, late_pzt=late_v, p50_pzt=p50_v, p99_pzt=p99_v,
                plant_late_torque=ps.get('motor_effort_late_pct', 'nan'),
                plant_late_pzt=ps.get('pzt_voltage_late_pct', 'nan'),
                plant_cycles=ps.get('motor_effort_cycles', '0'), cpu=cpu)


def run_lockstep(probe: Probe, rate: float, duration: float, log_dir: str,
                 layout: str = 'processes', priority: int = 0) -> float:
    probe.clear()
    with ProcessGroup(log_dir=log_dir) as group:
        start_graph(group, probe, rate, 'lockstep', duration, layout=layout, priority=priority)
        first = {}

        def started():
            if probe.recv['motor_effort'] and 'w' not in first:
                first['w'] = time.monotonic()
                first['n'] = len(probe.recv['joint_states'])
            return max(probe.recv['joint_states'], default=-1) >= int((duration - 0.01) * 1e9)
        plant = next(c for c in group.children if c.name == 'plant_sim')
        # the plant exits at stop_after: then only what is still in flight can arrive
        probe.spin_until(lambda: started() or plant.proc.poll() is not None, 600)
        ok = started() or probe.spin_until(started, 2.0)
        if not ok:
            print(f'  lockstep run incomplete: last stamp '
                  f'{max(probe.recv["joint_states"], default=-1) / 1e9:.3f} s', flush=True)
        wall = time.monotonic() - first.get('w', time.monotonic())
        steps = len(probe.recv['joint_states']) - first.get('n', 0)
        group.stop()
    return steps / wall if ok and wall > 0 else float('nan')


def print_realtime(r: dict, rate: float, layout: str, tag: str = '') -> None:
    flag = '' if r['ok'] else ' (INCOMPLETE)'
    print(f'realtime {rate:g} Hz, {LAYOUTS[layout]}{tag}: {ROBOT} + estimator + '
          f'vibration_damping (lqr_hybrid) + velocity_controller, {r["samples"]} '
          f'cycles ({r["skipped"]} samples not received; the plant skipped '
          f'{r["plant_skipped"]} in realtime overruns){flag}:')
    print(f'  sensor->torque: late {r["late_torque"]:.3f} %, latency p50 '
          f'{r["p50_torque"]:.3f} ms, p99 {r["p99_torque"]:.3f} ms')
    print(f'  sensor->estimator->damping->PZT: late {r["late_pzt"]:.3f} %, latency '
          f'p50 {r["p50_pzt"]:.3f} ms, p99 {r["p99_pzt"]:.3f} ms')
    print(f'  plant side (answer later than one period after its sample or none, '
          f'{r["plant_cycles"]} cycles from t = 1 s): motor_effort {r["plant_late_torque"]} %, '
          f'pzt_voltage {r["plant_late_pzt"]} %')
    print('  CPU of one core (after start-up): ' + ', '.join(
        f'{n} {v:.0f} %' for n, v in r['cpu'].items()), flush=True)


SUMMARY_KEYS = ('late_torque', 'late_pzt', 'p50_torque', 'p99_torque', 'p99_pzt',
                'plant_late_torque', 'plant_late_pzt')


def summarize(runs: list[dict]) -> dict:
    """Median of each figure over the runs, and its (min, max) under key + '_range'."""
    out = dict(runs[0])
    for key in SUMMARY_KEYS:
        vals = [float(r[key]) for r in runs]
        out[key] = statistics.median(vals)
        out[key + '_range'] = (min(vals), max(vals))
    return out


def print_summary(s: dict, rate: float, layout: str, tag: str = '') -> None:
    def fig(key, unit):
        lo, hi = s[key + '_range']
        return f'{s[key]:.3f}{unit} ({lo:.3f}-{hi:.3f})'
    print(f'realtime {rate:g} Hz, {LAYOUTS[layout]}{tag}, median (range) of the repeats: '
          f'torque late '
          f'{fig("late_torque", " %")}, PZT late {fig("late_pzt", " %")}, torque p50 '
          f'{fig("p50_torque", " ms")}, p99 '
          f'{fig("p99_torque", " ms")}; plant side torque late {fig("plant_late_torque", " %")}, '
          f'PZT late {fig("plant_late_pzt", " %")}', flush=True)


# Fast DDS's own writer timing, spelled out (an empty profile file would log an XML error)
DEFAULT_FASTDDS_PROFILE = (
    '<?xml version="1.0" encoding="UTF-8" ?>\n'
    '<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">\n'
    '  <data_writer profile_name="fastdds_default_writer" is_default_profile="true">\n'
    '    <times><heartbeatPeriod><sec>3</sec><nanosec>0</nanosec></heartbeatPeriod></times>\n'
    '  </data_writer>\n</profiles>\n')
DDS_DEFAULT_TAG = ", Fast DDS's default writer timing (heartbeat every 3 s)"


@contextlib.contextmanager
def fastdds_profile_file(path: Path):
    """The graph's children started inside use the Fast DDS profile `path` instead of
    flexarm's (runtime/env.py keeps a profile the environment names)."""
    saved = {v: os.environ.get(v) for v in FASTDDS_PROFILE_VARS}
    for v in FASTDDS_PROFILE_VARS:
        os.environ[v] = str(path)
    try:
        yield
    finally:
        for v, value in saved.items():
            if value is None:
                os.environ.pop(v, None)
            else:
                os.environ[v] = value


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--duration', type=float, default=10.0, help='sim seconds per graph run')
    ap.add_argument('--lockstep-duration', type=float, default=10.0)
    ap.add_argument('--repeats', type=int, default=5)
    ap.add_argument('--steps', type=int, default=2000)
    ap.add_argument('--rt-repeats', type=int, default=3,
                    help='realtime 500 Hz runs per layout (median and range are printed)')
    ap.add_argument('--no-1khz', action='store_true')
    ap.add_argument('--no-dds-baseline', action='store_true',
                    help="skip the interleaved 500 Hz runs of the headline layout with Fast "
                    "DDS's default writer timing instead of flexarm's profile")
    ap.add_argument('--layout', choices=tuple(LAYOUTS), action='append',
                    help='node layout(s) to measure (repeatable; default: all three)')
    ap.add_argument('--priority', type=int, default=50,
                    help='thread_priority (SCHED_FIFO) of the graph nodes; the probe runs at '
                    'priority - 10 (0: normal scheduling for all; default 50)')
    ap.add_argument('--time-limit', type=float, default=1800.0, metavar='S',
                    help='end the bench (and every node it started) after S s (0 = none)')
    args = ap.parse_args()
    arm_time_limit(args.time_limit, Path(__file__).name)
    args.layout = args.layout or list(LAYOUTS)

    print('load average at start: ' + ' '.join(f'{v:.2f}' for v in os.getloadavg())
          + f' ({os.cpu_count()} CPUs)')
    floor = measure_floor(args.duration, 0.0005, args.priority)
    print(f'timer floor (bench/timer_floor.py, {args.duration:g} s, every CPU at once):')
    print('\n'.join(describe(floor, args.duration)))
    print(f'core step cost (median of {args.repeats} x {args.steps} calls):')
    for name, us in bench_cores(args.steps, args.repeats).items():
        print(f'  {name:68s} {us:8.1f} µs')

    apply_ros_defaults()
    domain = acquire_domain_id()
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    import rclpy

    rclpy.init()

    from flexarm_nodes.runtime.realtime import set_fifo_priority

    if args.priority > 0:
        reason = set_fifo_priority(max(1, args.priority - 10))
        print(f'scheduling: graph nodes SCHED_FIFO {args.priority}, probe '
              f'{max(1, args.priority - 10)}' + (f' (probe: {reason})' if reason else ''))
    else:
        print('scheduling: normal (SCHED_OTHER) for every process')

    results = {}
    try:
        probe = Probe()
        log_dir = tempfile.mkdtemp(prefix='cascade_bench_')
        base = run_realtime(probe, 500.0, args.duration, log_dir, full=False,
                            priority=args.priority)
        print(f'baseline: realtime 500 Hz, {ROBOT} + velocity_controller only, '
              f'{base["samples"]} cycles ({base["skipped"]} not received): sensor->torque '
              f'late {base["late_torque"]:.3f} %, p50 {base["p50_torque"]:.3f} ms, p99 '
              f'{base["p99_torque"]:.3f} ms; plant side motor_effort late '
              f'{base["plant_late_torque"]} % of {base["plant_cycles"]}')
        rates = (500.0,) if args.no_1khz else (500.0, 1000.0)
        sps = {}
        dds_default = Path(log_dir) / 'fastdds_defaults.xml'
        dds_default.write_text(DEFAULT_FASTDDS_PROFILE)
        for layout in args.layout:
            for rate in rates:
                runs, plain = [], []
                ab = rate == 500.0 and layout == HEADLINE and not args.no_dds_baseline
                for _ in range(args.rt_repeats if rate == 500.0 else 1):
                    r = run_realtime(probe, rate, args.duration, log_dir, layout=layout,
                                     priority=args.priority)
                    runs.append(r)
                    print_realtime(r, rate, layout)
                    if ab:       # interleaved: the same machine state for both
                        with fastdds_profile_file(dds_default):
                            r = run_realtime(probe, rate, args.duration, log_dir,
                                             layout=layout, priority=args.priority)
                        plain.append(r)
                        print_realtime(r, rate, layout, DDS_DEFAULT_TAG)
                results[layout, rate] = summarize(runs)
                if len(runs) > 1:
                    print_summary(results[layout, rate], rate, layout)
                if plain:
                    results['fastdds_default'] = summarize(plain)
                    print_summary(results['fastdds_default'], rate, layout, DDS_DEFAULT_TAG)
            sps[layout] = run_lockstep(probe, 500.0, args.lockstep_duration, log_dir, layout,
                                       args.priority)
            print(f'lockstep, {LAYOUTS[layout]} (plant waits for motor_effort + pzt_voltage, '
                  f'controller waits for damping_velocity): {sps[layout]:.0f} steps/s')
        probe.close()
    finally:
        rclpy.shutdown()
        release_domain_id(domain)
    print('load average at end: ' + ' '.join(f'{v:.2f}' for v in os.getloadavg()))
    line = []
    for layout in sorted(args.layout, key=lambda name: name != HEADLINE):
        r = results[layout, 500.0]
        tag = '' if layout == HEADLINE else f'{layout}_'
        line.append(f'{tag}late_pct={r["late_torque"]:.3f} '
                    f'{tag}latency_p99_ms={r["p99_torque"]:.3f} '
                    f'{tag}lockstep_steps_per_s={sps[layout]:.0f} '
                    f'{tag}pzt_late_pct={r["late_pzt"]:.3f} '
                    f'{tag}plant_late_pct={r["plant_late_torque"]:.3f} '
                    f'{tag}plant_pzt_late_pct={r["plant_late_pzt"]:.3f} '
                    f'{tag}latency_p50_ms={r["p50_torque"]:.3f}')
    if 'fastdds_default' in results:
        r = results['fastdds_default']
        line.append(f'fastdds_default_plant_late_pct={r["plant_late_torque"]:.3f} '
                    f'fastdds_default_plant_pzt_late_pct={r["plant_late_pzt"]:.3f}')
    print('rate_hz=500 ' + ' '.join(line))
    return 0


if __name__ == '__main__':
    sys.exit(main())
