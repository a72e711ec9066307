"""Recorder throughput, CPU share and loss while the graph runs at its rates.

Graph: plant_sim (realtime, sensors at --rate: joint_states, strain, tip_accel; arm_markers
30 Hz; status) + mpc_planner when it is on main (20 Hz velocity_reference / planned
trajectory), + the inner-cascade nodes when they exist (velocity_controller,
vibration_damping, estimator; at the time of writing they are not on main, which the output
says). The recorder records everything for --duration seconds of sim time, is stopped with
SIGINT, and the bag is analysed:
- loss per 500 Hz stream = stamps expected between the first and last recorded stamp
  (period 1/rate) − distinct stamps recorded (so a dropped message anywhere is counted; an
  upper bound of the recorder's loss: plant_sim's own realtime overruns are printed beside
  it — at 2 kHz tudora3 cannot keep real time on this machine);
- throughput = messages (bytes) recorded while the plant streamed / that log-time span;
- CPU share = recorder (utime + stime) / wall time of the run, in % of one core; plant_sim's
  share measured the same way is printed as the baseline.
Median over --repeats. Last line: ``lost=<n> recorded=<m> cpu_pct=<c>`` (n, m summed over the
repeats, c the median).

    .venv/bin/python bench/recorder.py [--duration 10] [--repeats 3] [--robot tudora3]
"""
from __future__ import annotations

import argparse
import importlib.util
import os
import signal
import statistics
import sys
import tempfile
import time
from pathlib import Path

from flexarm_nodes.bag.reader import BagReader
from flexarm_nodes.bag.recording import cdr_stamp_ns
from flexarm_nodes.runtime.domain import acquire_domain_id, release_domain_id
from flexarm_nodes.runtime.env import apply_ros_defaults
from flexarm_nodes.runtime.launcher import ProcessGroup, node_argv

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import arm_time_limit  # noqa: E402  (bench/ sibling module)

STREAMS = ('joint_states', 'strain', 'tip_accel')
CASCADE = ('velocity_controller', 'vibration_damping', 'estimator')


def cpu_seconds(pid: int) -> float:
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def have_node(name: str) -> bool:
    return importlib.util.find_spec(f'flexarm_nodes.nodes.{name}') is not None


def one_run(args, workdir: Path, k: int) -> dict:
    bag = workdir / f'run{k}'
    group = ProcessGroup(log_dir=workdir / f'logs{k}')
    with group:
        rec = group.start('recorder', node_argv('recorder', params={
            'out': str(bag), 'discovery_period': 0.05}))
        extra = []
        if have_node('mpc_planner') and args.robot == 'tudora3':
            extra.append(group.start('mpc_planner', node_argv('mpc_planner')))
        for name in CASCADE:
            if have_node(name):
                extra.append(group.start(name, node_argv(name, params={'robot': args.robot})))
        time.sleep(args.settle)  # let the graph discover itself before the plant starts
        t0 = time.monotonic()
        cpu0 = cpu_seconds(rec.proc.pid)
        plant = group.start('plant_sim', node_argv('plant_sim', params={
            'robot': args.robot, 'clock_mode': 'realtime', 'sensor_rate': args.rate,
            'stop_after': args.duration, 'wait_for_subscribers': 1}))
        plant_cpu, deadline = 0.0, time.monotonic() + args.duration * 5 + 60
        while plant.proc.poll() is None and time.monotonic() < deadline:
            try:  # last reading before it exits = its CPU time (baseline)
                plant_cpu = cpu_seconds(plant.proc.pid)
            except (OSError, IndexError, ValueError):
                break
            time.sleep(0.1)
        plant_wall = time.monotonic() - t0
        time.sleep(1.0)  # drain: let the recorder write what is in flight
        wall = time.monotonic() - t0
        cpu = cpu_seconds(rec.proc.pid) - cpu0
        os.kill(rec.proc.pid, signal.SIGINT)
        rec.proc.wait(timeout=30)
        for child in extra:
            child.proc.send_signal(signal.SIGINT)
    log = group.log_text('plant_sim')
    reader = BagReader(bag)
    stamps: dict[str, set[int]] = {}
    from rclpy.serialization import deserialize_message

    from flexarm_msgs_py.convert import read_status
    from flexarm_msgs_py.topics import topic

    status_cls = topic('status').msg_class()
    skipped = rec_events = 0
    n = 0
    log_times, sizes, stream_times = [], [], []
    js_times = []
    for m in reader.messages():
        n += 1
        if m.topic.endswith('/status'):
            for e in read_status(deserialize_message(m.data, status_cls)):
                if e.name == 'plant_sim' and 'skipped_samples' in e.values:
                    skipped = int(e.values['skipped_samples'])
                if e.name == 'recorder':
                    rec_events = int(e.values.get('lost', 0))
        log_times.append(m.log_time)
        sizes.append(len(m.data))
        for key in STREAMS:
            if m.topic.endswith('/' + key):
                stamps.setdefault(key, set()).add(cdr_stamp_ns(m.data))
                stream_times.append(m.log_time)
                if key == 'joint_states':
                    js_times.append(m.log_time)
    if not stream_times:
        raise SystemExit(f'bench: no plant stream recorded in {bag}; logs in {workdir}')
    # throughput over the span in which the plant streamed (not the settle/drain margins)
    t_first, t_last = min(stream_times), max(stream_times)
    inside = [b for t, b in zip(log_times, sizes) if t_first <= t <= t_last]
    nbytes = sum(inside)
    period = 1e9 / args.rate
    gaps = 0
    for s in stamps.values():
        expected = int(round((max(s) - min(s)) / period)) + 1
        gaps += expected - len(s)
    lost = gaps  # an upper bound: includes anything plant_sim itself did not publish
    span = max(1e-9, (t_last - t_first) / 1e9)
    if 'Traceback' in log:
        print(log[-2000:], file=sys.stderr)
    return {'recorded': n, 'lost': lost, 'gaps': gaps, 'plant_skipped': skipped,
            'dds_lost_events': rec_events,
            'msgs_s': len(inside) / span,
            'js_hz': (len(js_times) - 1) / max(1e-9, (max(js_times) - min(js_times)) / 1e9),
            'mb_s': nbytes / span / 1e6,
            'cpu_pct': 100.0 * cpu / wall, 'topics': len(reader.topics),
            'streams': {k: len(v) for k, v in stamps.items()},
            'counts': {k.rsplit('/', 1)[-1]: v for k, v in reader.metadata.counts.items() if v},
            'plant_cpu_pct': 100.0 * plant_cpu / plant_wall,
            'extra': [c.name for c in extra]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--duration', type=float, default=10.0, help='sim seconds per run')
    ap.add_argument('--repeats', type=int, default=3)
    ap.add_argument('--robot', default='tudora3')
    ap.add_argument('--rate', type=float, default=500.0, help='plant sensor rate [Hz]')
    ap.add_argument('--keep', default='', metavar='DIR',
                    help='keep bags and logs in DIR (default: a temporary directory)')
    ap.add_argument('--settle', type=float, default=2.0, help='discovery time before start [s]')
    ap.add_argument('--time-limit', type=float, default=900.0, metavar='S',
                    help='end the bench (and every node it started) after S s (0 = none)')
    args = ap.parse_args()
    arm_time_limit(args.time_limit, Path(__file__).name)
    apply_ros_defaults()
    did = acquire_domain_id()
    os.environ['ROS_DOMAIN_ID'] = str(did)
    missing = [n for n in CASCADE if not have_node(n)]
    if missing:
        print(f'note: cascade nodes not on main ({", ".join(missing)}); graph = plant_sim'
              + (' + mpc_planner' if have_node('mpc_planner') else ''))
    runs = []
    try:
        with tempfile.TemporaryDirectory(prefix='bench_recorder_') as tmp_dir:
            tmp = args.keep or tmp_dir
            Path(tmp).mkdir(parents=True, exist_ok=True)
            for k in range(args.repeats):
                r = one_run(args, Path(tmp), k)
                runs.append(r)
                print(f'run {k}: recorded={r["recorded"]} lost={r["lost"]} (DDS sample-lost '
                      f'events {r["dds_lost_events"]}; plant_sim skipped_samples '
                      f'{r["plant_skipped"]}) '
                      f'{r["msgs_s"]:.0f} msg/s {r["mb_s"]:.3f} MB/s (joint_states received at '
                      f'{r["js_hz"]:.0f} Hz wall) cpu={r["cpu_pct"]:.1f}% '
                      f'(plant_sim {r["plant_cpu_pct"]:.1f}%) '
                      f'topics={r["topics"]} counts={r["counts"]} nodes=plant_sim+'
                      f'{"+".join(r["extra"]) or "-"}', flush=True)
    finally:
        release_domain_id(did)
    med = {k: statistics.median(r[k] for r in runs)
           for k in ('msgs_s', 'mb_s', 'cpu_pct', 'plant_cpu_pct', 'js_hz')}
    print(f'median over {len(runs)} runs of {args.duration:g} s at {args.rate:g} Hz '
          f'({args.robot}, joint_states at {med["js_hz"]:.0f} Hz wall): {med["msgs_s"]:.0f} msg/s, '
          f'{med["mb_s"]:.3f} MB/s, recorder CPU '
          f'{med["cpu_pct"]:.1f} % of one core (plant_sim {med["plant_cpu_pct"]:.1f} %, ratio '
          f'{med["cpu_pct"] / max(med["plant_cpu_pct"], 1e-9):.2f})')
    print(f'lost={sum(r["lost"] for r in runs)} recorded={sum(r["recorded"] for r in runs)} '
          f'cpu_pct={med["cpu_pct"]:.1f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
