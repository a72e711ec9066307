"""`flexarm demo`: the README's main job.

Until the full control cascade is wired into scenarios, the demo runs every shipped robot
through plant_sim and prints what flexarm measures: the first natural frequencies (free
decay and linearised, joints clamped) next to their closed-form/reference values, the
in-process real-time factor of the simulation loop, and a short run of the plant_sim node
over DDS (freerun, its own process) with the samples received and the node's real-time
factor. Exit 0 when every run worked, 1 otherwise.
"""
from __future__ import annotations

import argparse
import math


def register(sub) -> None:
    p = sub.add_parser('demo', help='run the shipped robots through plant_sim and print '
                       'what flexarm measures', description=__doc__.splitlines()[0])
    p.add_argument('--robot', action='append', metavar='NAME',
                   help='only this robot (repeatable; default: every shipped robot)')
    p.add_argument('--sim-seconds', type=float, default=2.0, metavar='S',
                   help='sim time of each plant_sim DDS run (default 2)')
    p.add_argument('--no-dds', action='store_true', help='skip the plant_sim DDS runs')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from flexarm_nodes.cli.cmd_robots import print_facts
    from flexarm_nodes.errors import ConfigError
    from flexarm_nodes.paths import shipped_robots
    from flexarm_nodes.sim.robot_facts import inprocess_speed, robot_facts

    robots = args.robot or shipped_robots()
    if not (0 < args.sim_seconds <= 600):
        raise ConfigError(f'--sim-seconds {args.sim_seconds}: must be in (0, 600] s')
    ok = True
    speeds = {}
    print('flexarm demo: shipped robots through plant_sim\n')
    for name in robots:
        print_facts(robot_facts(name, measure=True))
        steps, rtf = inprocess_speed(name, seconds=1.0, repeats=3)
        speeds[name] = rtf
        print(f'  in-process plant_sim loop: {steps:,.0f} plant steps/s, real-time factor '
              f'{rtf:.1f}x (2 kHz internal, 500 Hz sensors)')
        if not args.no_dds:
            ok &= _dds(name, args.sim_seconds)
        print()
    print('summary: ' + '  '.join(f'{k}_rtf={v:.1f}' for k, v in speeds.items()))
    return 0 if ok else 1


def _dds(name: str, sim_seconds: float) -> bool:
    from flexarm_nodes.cli.dds_probe import run_plant_over_dds
    from flexarm_nodes.scenarios.schema import load_scenario, scenario_file

    params = {'robot': name}
    if scenario_file(f'{name}_plant_only').is_file():
        sc = load_scenario(f'{name}_plant_only')
        params = sc.node_params(next(e for e in sc.nodes if e.node == 'plant_sim'))
    params.update(clock_mode='freerun', stop_after=float(sim_seconds), wait_for_subscribers=1,
                  status_rate=10.0, command_timeout=0.1)
    r = run_plant_over_dds(params, timeout=60.0 + 20 * sim_seconds)
    good = r.exit_code == 0 and r.samples > 0
    rtf = f'{r.node_rtf:.1f}x' if math.isfinite(r.node_rtf) else 'n/a'
    print(f'  plant_sim node over DDS (freerun, own process): {r.samples} joint_states '
          f'received up to t = {r.last_stamp_s:.3f} s, node real-time factor {rtf}, exit '
          f'code {r.exit_code}' + ('' if good else '  <- FAILED'))
    if not good:
        tail = [ln for ln in r.log.splitlines() if ln.strip()][-3:]
        for ln in tail:
            print(f'    {ln}')
    return good
