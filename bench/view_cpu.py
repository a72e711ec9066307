"""What `flexarm view` costs: CPU of the relay and of the plant with and without a Foxglove
client watching, and whether the plant keeps its 500 Hz.

Graph: plant_sim (tudora3, realtime, 500 Hz joint_states/strain/tip_accel, its markers and
status) and `flexarm view` on a free loopback port, each its own process. The bench process
counts joint_states (taken serialized) as the plant's delivered rate. --cycles pairs of
windows of --window s wall time each:
- unwatched: the relay is running, no client connected (it holds no ROS subscription);
- watched: a Foxglove WebSocket client (websockets, its own process, started for the window
  and stopped after it) is subscribed to every advertised channel and counts the message
  frames it receives (the relay subscribes to every topic that has a publisher).
Medians over the cycles; the rate ratio pairs each watched window with the unwatched one
before it. Per process: CPU = utime + stime (/proc/<pid>/stat, all threads) over the window,
as % of a core; relay µs per relayed message = relay CPU / frames the client received. Every
process started here is stopped on exit. Last line:

    relay_pct=<unwatched>/<watched> plant_pct=<unwatched>/<watched>
    relay_us_per_msg=<watched> frames_per_s=<watched> plant_samples_per_s=<unwatched>/<watched>
    watched_rate_ratio=<median of watched/unwatched joint_states rate, window pairs>

`--sdk` measures only the Foxglove SDK's share in-process (Channel.log to a subscribed
client, one message per ms, logged at once vs handed over every 20 ms as the relay does):

    sdk_paced_us=<µs CPU per message> sdk_batched_us=<µs CPU per message>

    .venv/bin/python bench/view_cpu.py [--window 5] [--cycles 3] [--start-timeout 120]
        [-- VIEW_OPTION ...]
    .venv/bin/python bench/view_cpu.py --sdk
"""
from __future__ import annotations

import argparse
import json
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from node_cpu import cpu_seconds  # noqa: E402


def free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def client_main(port: int) -> int:
    """The client process: subscribe to every channel advertised, print the frame count."""
    from websockets.sync.client import connect

    frames, seen, last = 0, set(), time.monotonic()
    with connect(f'ws://127.0.0.1:{port}', subprotocols=['foxglove.sdk.v1'],
                 open_timeout=30) as ws:
        while True:
            try:
                frame = ws.recv(timeout=0.2)
            except TimeoutError:
                frame = None
            if isinstance(frame, bytes):
                frames += frame[0] == 0x01
            elif frame is not None:
                msg = json.loads(frame)
                if msg['op'] == 'advertise':
                    new = [c for c in msg['channels'] if c['id'] not in seen]
                    seen.update(c['id'] for c in new)
                    ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                        {'id': c['id'], 'channelId': c['id']} for c in new]}))
            if time.monotonic() - last > 0.2:
                last = time.monotonic()
                print(f'{len(seen)} {frames}', flush=True)


class ClientReader(threading.Thread):
    """Reads the client process's '<channels> <frames>' lines."""

    def __init__(self, stream) -> None:
        super().__init__(daemon=True, name='client-reader')
        self.stream = stream
        self.channels = self.frames = 0

    def run(self) -> None:
        for line in self.stream:
            parts = line.split()
            if len(parts) == 2:
                self.channels, self.frames = int(parts[0]), int(parts[1])


def sdk_log_cost(n: int = 3000, batch_s: float = 0.02) -> dict[str, float]:
    """CPU per message of foxglove-sdk's Channel.log to one subscribed client (a process
    running client_main), messages arriving every 1 ms: logged at once vs handed over every
    `batch_s` (what the relay's flush_period does). The 1 ms sleep loop's own CPU is
    subtracted."""
    from flexarm_nodes.view.relay import FoxgloveRelay

    relay = FoxgloveRelay(port=0)
    relay.add_topic('/bench/joint_states', 'sensor_msgs/msg/JointState', 'float64 x\n')
    proc = subprocess.Popen([sys.executable, __file__, '--client', str(relay.port)],
                            stdout=subprocess.DEVNULL)
    try:
        end = time.monotonic() + 30
        while not relay.demanded() and time.monotonic() < end:
            time.sleep(0.01)
        payload = bytes(300)
        c0 = time.process_time()
        for _ in range(n):
            time.sleep(0.001)
        floor = time.process_time() - c0
        out = {}
        for mode in ('paced', 'batched'):
            c0, last = time.process_time(), time.monotonic()
            for k in range(n):
                if mode == 'paced':
                    relay.log('/bench/joint_states', payload, k)
                else:
                    relay.queue('/bench/joint_states', payload, k)
                    if time.monotonic() - last >= batch_s:
                        relay.flush()
                        last = time.monotonic()
                time.sleep(0.001)
            relay.flush()
            out[mode] = 1e6 * (time.process_time() - c0 - floor) / n
        return out
    finally:
        proc.terminate()
        proc.wait(timeout=10)
        relay.close()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--window', type=float, default=5.0, help='seconds per window')
    ap.add_argument('--cycles', type=int, default=3,
                    help='unwatched/watched window pairs (medians; the rate ratio is paired)')
    ap.add_argument('view_args', nargs='*', help='extra `flexarm view` options (after --)')
    ap.add_argument('--start-timeout', type=float, default=120.0)
    ap.add_argument('--client', type=int, metavar='PORT', help=argparse.SUPPRESS)
    ap.add_argument('--sdk', action='store_true',
                    help="only the SDK's own cost per message: logged at once vs in batches")
    args = ap.parse_args()
    if args.client:
        return client_main(args.client)
    if args.sdk:
        cost = sdk_log_cost()
        print(f'sdk_paced_us={cost["paced"]:.0f} sdk_batched_us={cost["batched"]:.0f}')
        return 0

    from flexarm_nodes.runtime.env import apply_ros_defaults

    apply_ros_defaults()
    import rclpy
    from rclpy.experimental import EventsExecutor

    from flexarm_msgs_py.qos import topic_qos
    from flexarm_msgs_py.topics import topic
    from flexarm_nodes.runtime.launcher import ProcessGroup, node_argv

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node('view_cpu_observer', namespace='/flexarm', context=ctx)
    count = [0]
    js = topic('joint_states')
    node.create_subscription(js.msg_class(), js.name, lambda _d: count.__setitem__(
        0, count[0] + 1), topic_qos('joint_states'), raw=True)
    executor = EventsExecutor(context=ctx)
    executor.add_node(node)

    def spin_for(seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.02)

    port = free_port()
    runs: dict[str, list[dict]] = {'unwatched': [], 'watched': []}
    with tempfile.TemporaryDirectory() as tmp, ProcessGroup(log_dir=Path(tmp)) as group:
        plant = group.start('plant_sim', node_argv('plant_sim', dict(
            robot='tudora3', clock_mode='realtime'))).proc.pid
        view = group.start('view', [sys.executable, '-m', 'flexarm_nodes.cli.main', 'view',
                                    '--port', str(port), *args.view_args]).proc.pid
        end = time.monotonic() + args.start_timeout
        while count[0] < 500 and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.02)
        if count[0] < 500:
            print(f'plant did not come up in {args.start_timeout:g} s', file=sys.stderr)
            return 1
        spin_for(2.0)
        for cycle in range(args.cycles):
            for phase in ('unwatched', 'watched'):
                proc = client = None
                pids = {'plant': plant, 'relay': view}
                if phase == 'watched':
                    proc = subprocess.Popen([sys.executable, __file__, '--client', str(port)],
                                            stdout=subprocess.PIPE, text=True)
                    client = ClientReader(proc.stdout)
                    client.start()
                    spin_for(3.0)   # connect, subscribe, the relay's subscriptions match
                    if proc.poll() is not None or not client.frames:
                        print('client failed', file=sys.stderr)
                        return 1
                    pids['client'] = proc.pid
                f0 = client.frames if client else 0
                s0, t0 = count[0], time.monotonic()
                c0 = {k: cpu_seconds(pid) for k, pid in pids.items()}
                spin_for(args.window)
                wall = time.monotonic() - t0
                cpu = {k: cpu_seconds(pid) - c0[k] for k, pid in pids.items()}
                frames = (client.frames if client else 0) - f0
                r = {'plant_pct': 100 * cpu['plant'] / wall,
                     'relay_pct': 100 * cpu['relay'] / wall,
                     'client_pct': 100 * cpu.get('client', 0.0) / wall,
                     'samples_per_s': (count[0] - s0) / wall,
                     'frames_per_s': frames / wall,
                     'relay_us': 1e6 * cpu['relay'] / max(1, frames)}
                runs[phase].append(r)
                print(f'cycle {cycle} {phase:<10} relay {r["relay_pct"]:5.1f} % core, plant '
                      f'{r["plant_pct"]:5.1f} % core, joint_states {r["samples_per_s"]:6.1f}/s,'
                      f' client {r["client_pct"]:4.1f} % core, '
                      f'{client.channels if client else 0} channels, '
                      f'{r["frames_per_s"]:7.1f} frames/s', flush=True)
                if proc is not None:
                    proc.terminate()
                    proc.wait(timeout=10)
                    spin_for(1.0)   # the relay notices and unsubscribes
    executor.shutdown()
    node.destroy_node()
    rclpy.shutdown(context=ctx)

    def med(phase: str, key: str) -> float:
        return statistics.median(r[key] for r in runs[phase])

    ratio = statistics.median(w['samples_per_s'] / max(1e-9, u['samples_per_s'])
                              for u, w in zip(runs['unwatched'], runs['watched']))
    print(f'relay_pct={med("unwatched", "relay_pct"):.1f}/{med("watched", "relay_pct"):.1f} '
          f'plant_pct={med("unwatched", "plant_pct"):.1f}/{med("watched", "plant_pct"):.1f} '
          f'relay_us_per_msg={med("watched", "relay_us"):.0f} '
          f'frames_per_s={med("watched", "frames_per_s"):.0f} '
          f'plant_samples_per_s={med("unwatched", "samples_per_s"):.0f}/'
          f'{med("watched", "samples_per_s"):.0f} watched_rate_ratio={ratio:.2f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
