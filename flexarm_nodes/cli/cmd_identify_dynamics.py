"""`flexarm identify-dynamics`: rigid-body dynamics with eq. 3 friction from a bag
(docs/identification.md).

    flexarm identify-dynamics --excitation-out FILE [--robot R --start-pose P …]
        a Fourier excitation (optimised for cond(W_b)) as a trajectory file for
        `flexarm execute FILE --record DIR`
    flexarm identify-dynamics BAG --out FILE [--method ols|consistent] [--no-friction]
        [--validate BAG2]
        identify from the bag's joint_states (motor angles, speeds, applied torques), write
        the model file the planners read, print the fit per joint
    flexarm identify-dynamics --study [--quick]
        the ind6 study: Table 4 of [Liang2024] next to ours (flexarm_studies)

Exit codes: 0 done; 1 the solve failed (status printed); 2 bad input (one line, nothing
written).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from flexarm_nodes.errors import ConfigError

PROG = 'flexarm identify-dynamics'
ILL_CONDITIONED = 1e8     # cond(W_b) above which the fit line warns


def register(sub) -> None:
    p = sub.add_parser('identify-dynamics', help='identify rigid dynamics + friction from a bag',
                       description='Identify the base parameters and the eq. 3 friction of a '
                       'joint-elastic robot (rigid approximation on the motor angles) from a '
                       'recorded excitation run, by ordinary or physically consistent least '
                       'squares; or write the excitation trajectory; or run the ind6 study.')
    p.add_argument('bag', metavar='BAG', nargs='?', default='',
                   help='bag directory or bare .mcap file of an excitation run')
    p.add_argument('--out', metavar='FILE', default='', help='write the model YAML here')
    p.add_argument('--method', choices=('ols', 'consistent'), default='consistent',
                   help='ols, or consistent: pseudo-inertia LMIs (default)')
    p.add_argument('--no-friction', action='store_true', help='leave eq. 3 friction out')
    p.add_argument('--robot', default='ind6', metavar='ROBOT',
                   help='robot name or file (elastic_joint; default ind6)')
    p.add_argument('--validate', metavar='BAG2', default='',
                   help='a second run: torque RMS per joint on it')
    p.add_argument('--compare-robot', action='store_true',
                   help='also print the error against the robot file (a simulated arm)')
    p.add_argument('--cutoff', type=float, default=4.0, metavar='HZ',
                   help='zero-phase low-pass of regressor and torque (default 4 Hz)')
    p.add_argument('--excitation-out', metavar='FILE', default='',
                   help='write an excitation trajectory file instead of identifying')
    p.add_argument('--start-pose', default='p1', metavar='POSE',
                   help="the robot file's named pose the excitation starts and ends at")
    p.add_argument('--period', type=float, default=6.0, metavar='S',
                   help='Fourier period (default 6 s)')
    p.add_argument('--periods', type=int, default=2, metavar='K',
                   help='periods in the file (default 2)')
    p.add_argument('--harmonics', type=int, default=5, metavar='L', help='default 5')
    p.add_argument('--amplitude', type=float, default=1.0, metavar='RAD',
                   help='largest excursion per joint from the start (default 1 rad)')
    p.add_argument('--iterations', type=int, default=40, metavar='K',
                   help='SLSQP iterations of the excitation design (default 40)')
    p.add_argument('--seed', type=int, default=0, help='random start of the design')
    p.add_argument('--force', action='store_true', help='overwrite --excitation-out')
    p.add_argument('--study', action='store_true', help='run the ind6 identification study')
    p.add_argument('--quick', action='store_true', help='--study with a short design')
    p.add_argument('--plot', metavar='PNG', default='',
                   help='--study: measured vs predicted validation torques as a PNG')
    p.set_defaults(func=run)


def _fail(msg: str) -> int:
    print(f'{PROG}: {msg}', file=sys.stderr)
    return 2


FLAGS = {'cutoff_hz': '--cutoff', 'period': '--period', 'harmonics': '--harmonics',
         'periods': '--periods', 'amplitude': '--amplitude', 'iterations': '--iterations',
         'seed': '--seed'}


def run(args: argparse.Namespace) -> int:
    from flexarm_nodes.identification.errors import IdentificationError

    modes = [bool(args.bag), bool(args.excitation_out), bool(args.study)]
    if sum(modes) != 1:
        return _fail('give exactly one of BAG (identify), --excitation-out FILE or --study')
    try:
        if args.study:
            return _study(args)
        if args.excitation_out:
            return _excitation(args)
        return _identify(args)
    except IdentificationError as err:   # a setting's field named as its flag
        msg = str(err)
        field = msg.split(' = ', 1)[0]
        if field in FLAGS:
            msg = f'{FLAGS[field]} {msg[len(field) + 3:]}'
        return _fail(msg)


# ------------------------------------------------------------------ excitation
def _excitation(args) -> int:
    import numpy as np

    from flexarm_msgs_py.values import Trajectory
    from flexarm_nodes.cli.progress_bar import ProgressBar
    from flexarm_nodes.identification.excitation import (
        ExcitationSettings,
        design_excitation,
        limit_box,
        sample,
    )
    from flexarm_nodes.identification.regressor import RigidRegressor, base_parameters
    from flexarm_nodes.identification.robot_model import robot_truth
    from flexarm_nodes.models.registry import build_plant
    from flexarm_nodes.offline import trajectory_file as tf

    out = Path(args.excitation_out)
    if out.exists() and not args.force:
        return _fail(f'--excitation-out {out}: already exists (--force overwrites it)')
    if not out.parent.is_dir():
        return _fail(f'--excitation-out {out}: folder {out.parent} does not exist')
    settings = ExcitationSettings(period=args.period, harmonics=args.harmonics,
                                  periods=args.periods, amplitude=args.amplitude,
                                  iterations=args.iterations, seed=args.seed)
    plant = build_plant(args.robot)
    truth = robot_truth(plant)
    poses = plant.spec.poses
    if args.start_pose not in poses:
        return _fail(f'--start-pose {args.start_pose!r}: expected one of '
                     + ', '.join(poses))
    start = np.asarray(poses[args.start_pose], dtype=float)
    reg = RigidRegressor(truth.model, truth.thresholds)
    base = base_parameters(reg, plant.position_limits)
    box = limit_box(start, plant.position_limits, plant.planner_velocity_limits,
                    plant.planner_acceleration_limits, settings.amplitude)
    bar = ProgressBar(settings.iterations, 'excitation')
    res = design_excitation(reg, base, start, box, settings,
                            progress=lambda k, total: bar.update(k))
    bar.update(settings.iterations, res.message[:40])
    bar.close()
    t, q, qd, qdd = sample(res.trajectory, settings.periods, 50.0)
    plan = tf.PlannedTrajectory(args.robot, 'excitation',
                                Trajectory(tuple(plant.joint_names), t, q, qd, qdd))
    tf.save(out, plan, plant, overwrite=args.force)
    print(f'{out}: {t[-1]:.1f} s excitation from pose {args.start_pose}, '
          f'cond(W_b) = {res.condition:.1f} (random start {res.start_condition:.3g}); '
          f'run it with: flexarm execute {out} --record DIR')
    return 0


# ------------------------------------------------------------------ identification
def _joint_data(bag: str, joint_names):
    """(t, θ, θ̇, τ) from the bag's joint_states (BagError / ConfigError on trouble)."""
    import numpy as np

    from flexarm_nodes.cli.bag_series import load_run

    run = load_run(bag)
    if run.joints is None or len(run.joints) < 50:
        raise ConfigError(f'{bag}: no joint_states recorded (or fewer than 50)')
    s = run.joints
    cols = {}
    for f in ('position', 'velocity', 'effort'):
        names = [f'{j}.{f}' for j in joint_names]
        missing = [c for c in names if c not in s.names]
        if missing:
            raise ConfigError(f'{bag}: joint_states has no {missing[0]} (the robot has '
                              f'{list(joint_names)})')
        cols[f] = np.column_stack([s.channel(c) for c in names])
    keep = np.concatenate([[True], np.diff(s.t) > 0])
    return s.t[keep], cols['position'][keep], cols['velocity'][keep], cols['effort'][keep]


def _identify(args) -> int:
    from flexarm_nodes.bag.errors import BagError
    from flexarm_nodes.cli.cmd_identify import out_file_reason
    from flexarm_nodes.identification import identified_model as im
    from flexarm_nodes.identification.pipeline import Identifier
    from flexarm_nodes.identification.robot_model import robot_truth
    from flexarm_nodes.identification.signals import FilterSettings, prepare
    from flexarm_nodes.models.registry import build_plant

    if not args.out:
        return _fail('--out FILE: required (where the model YAML goes)')
    why = out_file_reason(args.out, args.bag)
    if why:
        return _fail(f'--out {args.out}: {why}')
    filters = FilterSettings(cutoff_hz=args.cutoff)
    plant = build_plant(args.robot)
    truth = robot_truth(plant)
    try:
        raw = _joint_data(args.bag, plant.joint_names)
        val = _joint_data(args.validate, plant.joint_names) if args.validate else None
    except BagError as err:
        return _fail(str(err))
    data = prepare(*raw, settings=filters)
    vdata = prepare(*val, settings=filters) if val is not None else None
    ident = Identifier(truth.model, truth.thresholds, args.robot, plant.joint_names,
                       plant.position_limits, friction=not args.no_friction, filters=filters)
    res = ident.identify(data, args.method)
    if res.model is None:
        print(f'{PROG}: {res.status}', file=sys.stderr)
        return 1
    im.save(args.out, res.model)
    _print_fit(res, ident, data, vdata, plant.joint_names, args)
    if args.compare_robot:
        _print_truth_error(res.model, ident, truth, plant.joint_names)
    return 0


def _print_truth_error(model, ident, truth, joint_names) -> None:
    import numpy as np

    from flexarm_studies.ind6_identification import beta_errors

    e = beta_errors(model.beta, ident.base.of(truth.parameters(ident.friction)))
    print(f'vs the robot file: base parameters median {100 * np.median(e):.2f} %, max '
          f'{100 * np.max(e):.1f} % ({model.base_names[int(np.argmax(e))]})')
    if ident.friction:
        worst = np.zeros(len(joint_names))
        for i, name in enumerate(model.base_names):
            joint, par = name.split('.')
            if par.startswith('F'):
                j = joint_names.index(joint)
                worst[j] = max(worst[j], e[i])
        print('friction coefficients, worst per joint [%]: '
              + ' '.join(f'{100 * w:.1f}' for w in worst))


def _print_fit(res, ident, data, vdata, joint_names, args) -> None:
    rms = ident.validation_rms(res.model, data)
    print(f'{args.out}: {args.method}{"" if not args.no_friction else " (no friction)"}, '
          f'{ident.base.rank} base parameters, {res.model.samples // len(joint_names)} '
          'samples, '
          f'cond(W_b) = {res.condition:.1f}')
    if res.condition > ILL_CONDITIONED:
        print(f'warning: cond(W_b) = {res.condition:.3g}: the run does not excite every base '
              'parameter (a friction regime never reached?); those come out arbitrary')
    head = 'torque RMS [N·m]  ' + ''.join(f'{j:>10s}' for j in joint_names)
    print(head)
    print('identification    ' + ''.join(f'{v:10.3f}' for v in rms))
    if vdata is not None:
        vr = ident.validation_rms(res.model, vdata)
        print('validation        ' + ''.join(f'{v:10.3f}' for v in vr))
    if res.impossible:
        print(f'physically impossible (no physical robot has these base parameters; worst '
              f'violation {res.worst:.4g}):')
        for v in res.impossible:
            print(f'  {v.what} = {v.value:.4g} (expected {v.bound})')
    else:
        print('physically consistent: every mass > 0, every pseudo-inertia ⪰ 0, rotors and '
              'friction ≥ 0')


# ------------------------------------------------------------------ study
def _study(args) -> int:
    from flexarm_nodes.cli.progress_bar import ProgressBar
    from flexarm_nodes.identification.excitation import ExcitationSettings
    from flexarm_studies.ind6_identification import StudySettings, run_study
    from flexarm_studies.ind6_identification_text import study_lines

    if args.plot and not Path(args.plot).parent.is_dir():
        return _fail(f'--plot {args.plot}: folder {Path(args.plot).parent} does not exist')
    settings = StudySettings(excitation=ExcitationSettings(iterations=8, cond_samples=60)) \
        if args.quick else StudySettings()
    bar = ProgressBar(1, 'study')

    def progress(done, total, note):
        bar.total = total
        bar.update(done, note)

    result = run_study(settings, progress)
    bar.close()
    print('\n'.join(study_lines(result)))
    if args.plot:
        from flexarm_studies.ind6_identification_plot import write_study_png

        print(f'plot: {write_study_png(result, args.plot)}')
    return 0
