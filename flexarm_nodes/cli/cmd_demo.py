"""`flexarm demo`: the README's main job.

1. Every shipped robot through plant_sim: the first natural frequencies (free decay and
   linearised, joints clamped) next to their closed-form/reference values, the in-process
   real-time factor of the simulation loop, and a short run of the plant_sim node over DDS
   (freerun, its own process). `--quick` stops here.
2. [EAMPC] experiment 3 (scenario `tudora_exp3`) over real DDS: the conventional planner
   (β = 0), the elasticity-aware one (β = 1.5) with the model-based metric (the better choice
   on tudora3: docs/aware_payoff.md) and the paper's geometric metric beside it, each with the
   plane-1 hit and (unless --no-isolate) again without it. Each run starts plant_sim
   (lockstep), vibration_damping (strain feedback, Table 1 gains), velocity_controller,
   mpc_planner and a recorder as separate processes (cli/scenario_run.py, as `flexarm bringup
   --record --until-reached`), waits until the planner reports the goal reached (or the
   timeout) and stops everything. Then `flexarm report` writes the Markdown report and PNG
   plots of the conventional and aware bags, and the demo prints time to reach, f11 peak and
   the plane-1 strain settling time and RMS ratio aware / conventional, and last the isolated
   plane-1 decay (hit run − quiet run, first passage to 10 % of the hit), aware vs
   conventional (scenarios/comparison.py).

Exit 0 when everything worked, 1 when a run failed (a node failed, a goal was not reached in
time), 2 for bad options.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
import time
from pathlib import Path

EXPERIMENT = 'tudora_exp3'
THRESHOLD_UE = 5.0
AWARE_BETA = 1.5
LATE_GOAL_S = 0.1   # a goal accepted later than this after the hit: runs not comparable
AWARE_METRIC = 'model'      # docs/aware_payoff.md: the better choice on tudora3
#: (label, β, metric) of the hit runs; each has a '<label>_quiet' twin unless --no-isolate
RUNS = (('conventional', 0.0, 'geometric'), ('aware', AWARE_BETA, AWARE_METRIC),
        ('aware_geometric', AWARE_BETA, 'geometric'))


def register(sub) -> None:
    p = sub.add_parser('demo', help='shipped robots through plant_sim, then [EAMPC] '
                       'experiment 3 conventional vs elasticity-aware over DDS',
                       description=__doc__.splitlines()[0])
    p.add_argument('--quick', action='store_true',
                   help='only the natural frequencies and plant_sim speeds (part 1)')
    p.add_argument('--out', metavar='DIR', default='',
                   help='where the bags, logs and report go (default: a new folder under '
                   './runs/)')
    p.add_argument('--timeout', type=float, default=240.0, metavar='S',
                   help='wall seconds each experiment run may take to reach its goal '
                   '(default 240)')
    p.add_argument('--isolate', action='store_true', default=True,
                   help="the default: also run every planner without the plane-1 hit and "
                   "print the disturbance's own decay (hit run − quiet run)")
    p.add_argument('--no-isolate', dest='isolate', action='store_false',
                   help='skip the runs without the hit (halves part 2; no isolated decay)')
    p.add_argument('--robot', action='append', metavar='NAME',
                   help='part 1: only this robot (repeatable; default: every shipped robot)')
    p.add_argument('--sim-seconds', type=float, default=2.0, metavar='S',
                   help='part 1: sim time of each plant_sim DDS run (default 2)')
    p.add_argument('--no-dds', action='store_true', help='part 1: skip the plant_sim DDS runs')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from flexarm_nodes.errors import ConfigError

    if not (0 < args.sim_seconds <= 600):
        raise ConfigError(f'--sim-seconds {args.sim_seconds}: must be in (0, 600] s')
    if not (0 < args.timeout <= 3600):
        raise ConfigError(f'--timeout {args.timeout}: must be in (0, 3600] s')
    out = None
    if not args.quick:
        out = Path(args.out) if args.out else \
            Path('runs') / time.strftime('demo-%Y%m%d-%H%M%S')
        if out.exists() and (not out.is_dir() or any(out.iterdir())):
            raise ConfigError(f'--out {out}: exists and is not an empty folder')
    ok = frequencies(args)
    if args.quick:
        return 0 if ok else 1
    return experiment(out, args.timeout, args.isolate) if ok else 1


def frequencies(args: argparse.Namespace) -> bool:
    """Part 1 (module docstring); True when every run worked."""
    from flexarm_nodes.cli.cmd_robots import print_facts
    from flexarm_nodes.paths import shipped_robots
    from flexarm_nodes.sim.robot_facts import inprocess_speed, robot_facts

    robots = args.robot or shipped_robots()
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
    sys.stdout.flush()
    return ok


def experiment(out: Path, timeout: float, isolate: bool = False) -> int:
    """Part 2 (module docstring): 0 ok, 1 a run or the report failed."""
    import contextlib
    import io

    from flexarm_nodes.cli.scenario_run import run_scenario
    from flexarm_nodes.scenarios.overrides import apply_overrides
    from flexarm_nodes.scenarios.schema import load_scenario

    if 'ROS_DOMAIN_ID' not in os.environ:  # a graph of its own (nobody else's nodes)
        from flexarm_nodes.runtime.domain import acquire_domain_id

        os.environ['ROS_DOMAIN_ID'] = str(acquire_domain_id())
    base = load_scenario(EXPERIMENT)
    print(f'\n[EAMPC] experiment 3 over DDS ({base.description})')
    print(f'  processes: recorder, {", ".join(e.name for e in base.nodes)} (lockstep, '
          f'ROS_DOMAIN_ID={os.environ["ROS_DOMAIN_ID"]}); output in {out}')
    bags = {}
    runs = [(label, beta, metric, True) for label, beta, metric in RUNS]
    if isolate:
        runs += [(f'{label}_quiet', beta, metric, False) for label, beta, metric in RUNS]
    for label, beta, metric, hit in runs:
        sc = apply_overrides(base, [f'mpc_planner.beta={beta}', f'mpc_planner.metric={metric}'])
        if not hit:  # the same run without the plane-1 hit: static equilibrium at start
            sc = dataclasses.replace(sc, start_elastic=())
        log: list[str] = []
        t0 = time.monotonic()
        res = run_scenario(sc, out / label, sc.duration, record=True, until_reached=True,
                           settle=2.0, timeout=timeout, bag_name=f'exp3_{label}',
                           say=log.append)
        if res.interrupted:
            print(f'flexarm demo: interrupted; logs in {out / label}/logs', file=sys.stderr)
            return 130
        if res.code or not res.reached:
            print(f'  {label} (β = {beta:g}, {metric}): FAILED: {res.reason}; logs in '
                  f'{out / label}/logs', file=sys.stderr)
            return 1
        print(f'  {label:24s} (β = {beta:g}, {metric:9s}): goal reached, '
              f'{time.monotonic() - t0:.1f} s wall; bag {res.bag}', flush=True)
        bags[label] = res.bag
    from flexarm_nodes.cli import cmd_report
    from flexarm_nodes.cli.bag_series import load_run
    from flexarm_nodes.scenarios.comparison import comparison_lines, goal_run_figures

    report_dir = out / 'report'
    text = io.StringIO()
    with contextlib.redirect_stdout(text), contextlib.redirect_stderr(text):
        code = cmd_report.run(argparse.Namespace(
            bag=str(bags['aware']), compare=str(bags['conventional']), out=str(report_dir),
            threshold=THRESHOLD_UE))
    if code:
        print(f'flexarm demo: the report failed: {text.getvalue().strip()}', file=sys.stderr)
        return 1
    figs = {k: goal_run_figures(load_run(bags[k]), 'gauge1', THRESHOLD_UE)
            for k in ('conventional', 'aware')}
    pngs = sorted(p.name for p in report_dir.glob('*.png'))
    print(f'\n  bags: {", ".join(str(b) for b in bags.values())}')
    print(f'  report (conventional vs aware): {report_dir / "report.md"}; plots ({len(pngs)}): '
          f'{", ".join(pngs)}')
    print(f'\n  comparison (sim time; plane-1 strain = gauge1 about its final offset, from the '
          f'hit at t = 0; aware = β {AWARE_BETA:g}, {AWARE_METRIC} metric):')
    for line in comparison_lines(figs['conventional'], figs['aware'], THRESHOLD_UE):
        print(line)
    rr = figs['aware'].rms / figs['conventional'].rms if figs['conventional'].rms else math.nan
    summary = (f'experiment3: conventional_reach_s={_v(figs["conventional"].time_to_reach_s)} '
               f'aware_reach_s={_v(figs["aware"].time_to_reach_s)} '
               f'aware_f11_peak={figs["aware"].f11_peak:.3f} rms_ratio={rr:.3f}')
    if isolate:
        summary += ' ' + _isolated(bags, base)
    else:
        print('  (the strain includes what the motion itself induces; run without --no-isolate '
              "to also run each planner without the hit and print the hit's own decay)")
    print(summary)
    return 0


def _isolated(bags: dict, base) -> str:
    """Print the isolated plane-1 decay table (the demo's last lines); the summary fields."""
    from flexarm_nodes.cli.bag_series import load_run
    from flexarm_nodes.models.registry import build_plant
    from flexarm_nodes.scenarios.comparison import (
        accepted_after_start,
        decay_lines,
        isolated_plane1_decay,
    )

    # one period of the lowest clamped mode at the start pose (plane 1, ≈ 4 Hz on tudora3)
    window = 1.0 / float(build_plant(base.robot).natural_frequencies(base.start_q)[0])
    labels = {label: f'{label.split("_")[0]} ({"β=0" if beta == 0 else metric})'
              for label, beta, metric in RUNS}
    runs = {k: (load_run(bags[k]), load_run(bags[f'{k}_quiet'])) for k in labels}
    try:
        decays = {k: isolated_plane1_decay(hit, quiet, window)
                  for k, (hit, quiet) in runs.items()}
    except ValueError as err:   # e.g. a bag without gauge1 or runs that do not overlap
        print(f'\n  isolated plane-1 decay: not computed: {err}')
        return 'isolated=failed'
    print()
    for line in decay_lines(decays, labels):
        print(line)
    late = {k: t for k, (hit, _) in runs.items()
            if (t := accepted_after_start(hit)) > LATE_GOAL_S}
    if late:  # the hit decayed (partly) with the arm still at rest: another experiment
        print('  (not comparable: the goal was accepted ' + ', '.join(
            f'{t:.2f} s after the hit in the {k} run' for k, t in late.items()) +
            f', later than {LATE_GOAL_S:g} s: the hit decayed with the arm at rest; run again)')
    conv = decays['conventional']
    fields = [f'{k}_decay_s={_v(d.decay_time_s if math.isfinite(d.decay_time_s) else None)}'
              for k, d in decays.items()]
    for k, d in decays.items():
        if k != 'conventional':
            fields.append(f'{k}_decay_ratio={_ratio(d.decay_time_s, conv.decay_time_s):.3f}')
            fields.append(f'{k}_rate_ratio={_ratio(d.decay_rate, conv.decay_rate):.3f}')
    return ' '.join(fields)


def _ratio(a: float, b: float) -> float:
    return a / b if math.isfinite(b) and b > 0 else math.nan


def _v(x: float | None) -> str:
    return 'never' if x is None else f'{x:.2f}'


def _dds(name: str, sim_seconds: float) -> bool:
    from flexarm_nodes.cli.dds_probe import run_plant_over_dds
    from flexarm_nodes.scenarios.schema import load_scenario, scenario_file

    params = {'robot': name}
    if scenario_file(f'{name}_plant_only').is_file():
        sc = load_scenario(f'{name}_plant_only')
        params = sc.node_params(next(e for e in sc.nodes if e.node == 'plant_sim'))
    params.update(clock_mode='freerun', stop_after=float(sim_seconds), wait_for_subscribers=1,
                  status_period=0.1, command_timeout=0.1)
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
