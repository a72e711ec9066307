"""`flexarm cascade`: the inner-cascade studies of [OptPZT]/[DelayKF]/[EAMPC] as in-process batch
runs, printed next to the papers' figures (settling times, RMS ratios, decay rates)."""
from __future__ import annotations

import argparse

import numpy as np


def register(sub) -> None:
    p = sub.add_parser('cascade', help="damping laws vs the papers' figures",
                       description='Run the vibration-damping studies in-process (no ROS): '
                       'piezo_link quintic settling with pzt_velocity vs off ([OptPZT]), '
                       'fem_link tip-acceleration RMS ratio with lqr_hybrid over input delays, '
                       'with and without feed-forward, with the LQR weight on z or on the '
                       'predicted state, estimated or true state, at 2 and 5 ms ([DelayKF]), '
                       'tudora3 strain_feedback '
                       'decay over q2 ([EAMPC]); prints each beside the paper figure.')
    p.add_argument('--only', choices=('piezo', 'fem', 'tudora', 'table3', 'fem-disturbance',
                                        'liang2024'),
                   action='append',
                   help='run only these studies (repeatable); table3 ([OptPZT] Table 3: '
                   'quintic vs GA vs GA + PZT and ZV/ZVD/EI-shaped quintics on the model and '
                   'on a rig), fem-disturbance ([DelayKF] with the disturbance as a hub '
                   'torque, in the PZT channel or at the tip, delay 0-6 dT at 2 and 5 ms, '
                   'hybrid vs feedback only; ~80 s) and liang2024 ([Liang2024] on ind6: line '
                   'original vs collocation vs ZV) run only when named')
    p.add_argument('--liang-ramp', type=float, default=None, metavar='S',
                   help='liang2024: speed-ramp time of the line [s]; with --liang-n one '
                   'case (default: two cases, ramps 0.5 s with N = 12 and 0.1 s with N = 20)')
    p.add_argument('--liang-n', type=int, default=None, metavar='N',
                   help='liang2024: collocation intervals N (see --liang-ramp)')
    p.add_argument('--liang-tolerance', type=float, default=2.0, metavar='MM',
                   help='liang2024: collocation path tolerance [mm] (default 2)')
    p.add_argument('--liang-plot', default='', metavar='PNG',
                   help='liang2024: write the residual traces of each case to this PNG '
                   '(case k > 1 as NAME-k.png)')
    p.add_argument('--generations', type=int, default=60,
                   help='table3: GA generations (default 60)')
    p.add_argument('--population', type=int, default=50,
                   help='table3: GA population (default 50)')
    p.add_argument('--ga-seed', type=int, default=0, help='table3: GA seed (default 0)')
    p.add_argument('--rig-freq-scale', type=float, default=1.05,
                   help='table3 case (b): first clamped frequency x this (default 1.05)')
    p.add_argument('--rig-damping-scale', type=float, default=1.5,
                   help='table3 case (b): modal damping ratio x this (default 1.5)')
    p.add_argument('--rig-bandwidth', type=float, default=10.0,
                   help='table3 case (b): hub PI velocity-loop bandwidth [Hz] (default 10)')
    p.add_argument('--lqr-q0', type=float, default=1e10,
                   help='fem study: LQR state weight Q0 (default 1e10)')
    p.add_argument('--strain-gains', type=float, nargs=6, metavar='K',
                   default=[0.0014, 0, 0, 0, 0, -0.0024],
                   help='tudora study: strain_gains (3x2 row-major; default near the best '
                   'free-decay k_11 at q2 = 0)')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from flexarm_studies import paper_runs as pr

    only = set(args.only or ('piezo', 'fem', 'tudora'))
    if not (np.isfinite(args.lqr_q0) and args.lqr_q0 > 0):
        print('flexarm cascade: --lqr-q0 must be > 0')
        return 2
    table3 = table3_settings(args) if 'table3' in only else None   # bad values: exit 2 first
    liang = liang_settings(args) if 'liang2024' in only else None
    if 'piezo' in only:
        print('[OptPZT] / piezo_link: quintic 0 -> pi/2 rad in 0.5 s, settling of the root '
              'strain to 1 µε (0.1 V)')
        for bw in (10.0, 20.0):
            s = pr.piezo_settling(bandwidth_hz=bw)
            print(f'  PI {bw:g} Hz  off: {s.settle_off:.2f} s ([OptPZT] quintic: '
                  f'{pr.OPTPZT_FIGURES["quintic"]} s)   pzt_velocity k={s.pzt_gain:g} V·s/µε: '
                  f'{s.settle_pzt:.2f} s ([OptPZT] optimal+PZT: '
                  f'{pr.OPTPZT_FIGURES["optimal+pzt"]} s,'
                  f' optimal alone {pr.OPTPZT_FIGURES["optimal"]} s)   residual at 1.5 s: '
                  f'{s.residual_off:.0f} -> {s.residual_pzt:.0f} µε, peak {s.peak_voltage:.0f} V')
    if 'fem' in only:
        s = pr.fem_rms_ratios(q0=args.lqr_q0)
        print(f'[DelayKF] / fem_link: two-tone hub torque at {s.frequencies[0]:.2f} and '
              f'{s.frequencies[1]:.2f} Hz, RMS(tip accel) lqr_hybrid / off, Q0 = {s.q0:g}, '
              f'R = {s.r:g}')
        for h in sorted({h for h, _ in s.ratios}):
            print(f'  delay {h} dT: without feed-forward {100 * s.ratios[(h, False)]:.1f} %, '
                  f'hybrid (with K_f) {100 * s.ratios[(h, True)]:.1f} %   '
                  f'peak {s.peak_voltage[(h, True)]:.0f} V')
        print(f'  [DelayKF]: {100 * pr.DELAYKF_FIGURES["delay_0"]:.0f} % at 0 dT -> '
              f'{100 * pr.DELAYKF_FIGURES["delay_3"]:.0f} % at 3 dT; hybrid '
              f'{100 * pr.DELAYKF_FIGURES["hybrid"]:.1f} %')
        ff = pr.fem_feedforward_study(q0=args.lqr_q0)
        print(f'  feed-forward at 0 dT: {100 * ff.residual:.0f} % of the hub torque\'s modal '
              f'input (‖Γ_f − Γ̄ K_f‖ / ‖Γ_f‖) is out of the PZT\'s reach; RMS ratio with the '
              f'estimated torque {100 * ff.ratios[(False, False)]:.1f} -> '
              f'{100 * ff.ratios[(False, True)]:.1f} %, with the true torque '
              f'{100 * ff.ratios[(True, False)]:.1f} -> {100 * ff.ratios[(True, True)]:.1f} %')
        dw = pr.fem_delay_weighting(q0=args.lqr_q0)

        def series(d, cost, oracle) -> str:
            return ' / '.join(f'{100 * d.ratios[(cost, oracle, h)]:.1f}' for h in d.delays)
        print('  delay ' + '/'.join(str(h) for h in dw.delays) + ' dT with Q0·I on the '
              'predicted state x(k+h) = Φ^h z instead of z (lqr_cost predicted): '
              f'{series(dw, "predicted", False)} %, hybrid '
              + ' / '.join(f'{100 * dw.hybrid[h]:.1f}' for h in dw.delays) + ' %')
        print('  same, the law given the true modal state: Q0·I on z '
              f'{series(dw, "delay_free", True)} %, on x(k+h) {series(dw, "predicted", True)} %')
        d5 = pr.fem_delay_weighting(delays=tuple(range(7)), q0=args.lqr_q0, sensor_rate=200.0,
                                    hybrid=False)
        print(f'  dT = {1e3 * d5.sample_time:g} ms ([DelayKF]\'s dT is lost), delay '
              + '/'.join(str(h) for h in d5.delays) + ' dT: Q0·I on z '
              f'{series(d5, "delay_free", False)} % (true state '
              f'{series(d5, "delay_free", True)} %), on x(k+h) {series(d5, "predicted", False)} %')
    if 'tudora' in only:
        res = pr.tudora_decay(args.strain_gains)
        print('[EAMPC] / tudora3: link-1 decay rate after an initial deflection, arm '
              'straight (q3 = 0), strain_gains ' + str(list(args.strain_gains)))
        for q2, (off, sf) in res.items():
            print(f'  q2 = {q2:+.3f} rad (|cos q2| = {abs(np.cos(q2)):.2f}): off {off:.2f} 1/s,'
                  f' strain_feedback {sf:.2f} 1/s')
    if table3 is not None:
        run_table3_text(table3)
    if 'fem-disturbance' in only:
        run_disturbance_text(args.lqr_q0)
    if liang is not None:
        run_liang_text(liang, args.liang_plot)
    return 0


def run_disturbance_text(q0: float) -> None:
    """[DelayKF]'s RMS-ratio study for each disturbance input, with a progress bar (stderr)."""
    from flexarm_nodes.cli.progress_bar import ProgressBar
    from flexarm_studies import delaykf_disturbance as dd

    s = dd.DisturbanceStudySettings(q0=q0)
    bar = ProgressBar(dd.n_runs(s), 'runs')
    rows = dd.run_study(s, bar.update)
    bar.close()
    print('\n'.join(dd.study_lines(rows, s)))


def run_liang_text(cases, plot: str = '') -> None:
    """Run each [Liang2024] case, print its table (and write its PNG)."""
    from pathlib import Path

    from flexarm_studies.liang2024_experiment import run_liang2024
    from flexarm_studies.liang2024_plot import write_liang2024_png
    from flexarm_studies.liang2024_text import liang2024_lines

    for k, settings in enumerate(cases):
        res = run_liang2024(settings)
        print('\n'.join(liang2024_lines(res)))
        if plot:
            path = Path(plot) if k == 0 else Path(plot).with_name(
                f'{Path(plot).stem}-{k + 1}{Path(plot).suffix}')
            print(f'  plot: {write_liang2024_png(res, path)}')


def liang_settings(args: argparse.Namespace):
    """The [Liang2024] study's cases (LiangSettings each); ConfigError (exit 2) naming the
    bad flag."""
    from flexarm_nodes.errors import ConfigError
    from flexarm_studies.liang2024_experiment import COMPARISON_CASES as LIANG_CASES
    from flexarm_studies.liang2024_experiment import LiangSettings

    tol = args.liang_tolerance
    if not (np.isfinite(tol) and 1e-3 <= tol <= 1000.0):
        raise ConfigError(f'--liang-tolerance {tol:g} mm: expected a value in [0.001, 1000] mm')
    if args.liang_plot and not args.liang_plot.endswith('.png'):
        raise ConfigError(f'--liang-plot {args.liang_plot}: expected a file name ending in '
                          '.png')
    cases = LIANG_CASES
    if args.liang_ramp is not None or args.liang_n is not None:
        ramp = LIANG_CASES[0][0] if args.liang_ramp is None else args.liang_ramp
        cases = ((ramp, LIANG_CASES[0][1] if args.liang_n is None else args.liang_n),)
    try:
        return [LiangSettings(ramp=r, n_intervals=n, path_tolerance=tol * 1e-3)
                for r, n in cases]
    except ConfigError as err:
        msg = str(err)
        for key, flag in (('ramp', '--liang-ramp'), ('N =', '--liang-n')):
            if msg.startswith(key):
                msg = flag + msg[len(key):]
        raise ConfigError(msg) from None


def table3_settings(args: argparse.Namespace):
    """The Table 3 study's settings from the options; ConfigError (exit 2) naming a bad
    value and its range."""
    from flexarm_nodes.errors import ConfigError
    from flexarm_nodes.offline.optimisers import GaSettings
    from flexarm_studies.optpzt_table3 import Table3Settings

    try:
        ga = GaSettings(population=args.population, generations=args.generations,
                        seed=args.ga_seed)
        return Table3Settings(ga=ga, freq_scale=args.rig_freq_scale,
                              damping_scale=args.rig_damping_scale,
                              bandwidth_hz=args.rig_bandwidth)
    except ConfigError as err:                   # the message names the field: name the flag
        msg = str(err)
        key = msg.split(' ', 1)[0]
        raise ConfigError(_TABLE3_FLAGS.get(key, key) + msg[len(key):]) from None


_TABLE3_FLAGS = {'population': '--population', 'generations': '--generations',
                 'seed': '--ga-seed', 'freq_scale': '--rig-freq-scale',
                 'damping_scale': '--rig-damping-scale', 'bandwidth_hz': '--rig-bandwidth'}


def run_table3_text(settings) -> None:
    """Run the study with a progress bar over the GA's generations (stderr), print the table."""
    from flexarm_nodes.cli.progress_bar import ProgressBar
    from flexarm_studies.optpzt_table3 import run_table3
    from flexarm_studies.optpzt_table3_text import table3_lines

    bar = ProgressBar(settings.ga.generations + 1, 'GA')
    res = run_table3(settings, lambda g, best, mean: bar.update(g + 1, f'best={best:.3e}'))
    bar.close()
    print('\n'.join(table3_lines(res)))
