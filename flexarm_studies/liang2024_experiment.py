"""[Liang2024] §4.2 on ind6: the flange moves on a straight line from P1 to P2 at 200 mm/s,
executed four ways, and the residual vibration after the stop is measured at the flange IMU.

Moves (all from the robot file's pose `p1`; offline/cartesian_line.py for the line):

- original: the line through inverse kinematics (cosine speed ramps of `ramp` s);
- collocation: the original re-planned by Chebyshev collocation (planning/collocation.py,
  N = 12 by default, same duration, flange within `path_tolerance` of the line);
- ZV 8 Hz ζ 0.4: the original convolved with the paper's ZV shaper;
- ZV own: the original convolved with a ZV shaper at the arm's own residual frequency,
  measured from the original run's residual (peak of its spectrum) with the damping ratio of
  the linearised mode nearest to it at the stop pose.

Each runs in-process (control/closed_loop.py: the elastic-joint plant and the
velocity_controller's trajectory mode, 500 Hz) for the move plus `settle_window` s.
Signal: the world-vertical component of the IMU's specific force (the paper's Z axis),
minus its mean over the last 0.5 s, smoothed by a 10 ms centred moving average (the IMU
noise is 0.02 m/s²). Figures, all from the original's stop time t_f (the paper's Fig. 7
shares one time axis): residual peak = max |a_z| after t_f; vibration duration = time after
t_f at which |a_z| last exceeds the threshold, which is 0.3 / 2.71 = 11.1 % of the
original's residual peak (the paper's 0.3 against its peak 2.71) but at least NOISE_FLOOR
= 0.05 m/s²; added time = the move's
extra duration; path deviation = max ‖P(t) − KINE(q_cmd(t))‖ of the commanded move
(eq. 21, the original held at P2 after t_f). Rows only; text in :mod:`.liang2024_text`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flexarm_nodes.control.closed_loop import RunSpec, run_closed_loop, settling_time
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline import shapers
from flexarm_nodes.offline.cartesian_line import flange_pose, plan_line
from flexarm_nodes.offline.shaper_modes import plant_modes
from flexarm_nodes.offline.trajectory_file import controller_limits
from flexarm_nodes.planning.casadi_dynamics import RigidDynamics
from flexarm_nodes.planning.collocation import (
    CollocationSettings,
    NodeLimits,
    flange_path,
    optimise,
)

#: [Liang2024] §4.2 and Fig. 7 (acceleration amplitudes in the paper's sensor unit)
PAPER = {'p1': (0.590, 0.0, 0.294), 'p2': (1.317, 0.0, 0.294), 'speed': 0.2,
         'peak_original': 2.71, 'peak_optimised': 1.04, 'peak_zv': 1.15,
         'settle_original': 1.58, 'settle_optimised': 0.46, 'settle_zv': 0.69,
         'threshold': 0.3, 'peak_change': -61.62, 'duration_change': -70.89,
         'zv_delay': 0.4, 'zv_frequency': 8.0, 'zv_damping': 0.4, 'deviation_mm': 0.5}
THRESHOLD_FRACTION = PAPER['threshold'] / PAPER['peak_original']
#: [m/s²] lowest threshold: above the smoothed IMU noise (0.02 m/s² per sample)
NOISE_FLOOR = 0.05


@dataclass(frozen=True)
class LiangSettings:
    """robot; ramp: the line's speed-ramp time [s] (0.05 .. 1.5); n_intervals: collocation N
    (4 .. 40); path_tolerance [m]; settle_window: time simulated after the original's stop
    [s] (1 .. 10); sensor_rate [Hz]; dt: sample time of the planned moves [s]."""

    robot: str = 'ind6'
    ramp: float = 0.5
    n_intervals: int = 12
    path_tolerance: float = 2e-3
    settle_window: float = 2.5
    sensor_rate: float = 500.0
    dt: float = 0.002

    def __post_init__(self) -> None:
        if not (math.isfinite(self.ramp) and 0.05 <= self.ramp <= 1.5):
            raise ConfigError(f'ramp {self.ramp:g} s: expected a value in [0.05, 1.5] s')
        if not (math.isfinite(self.settle_window) and 1.0 <= self.settle_window <= 10.0):
            raise ConfigError(f'settle_window {self.settle_window:g} s: expected a value in '
                              '[1, 10] s')
        CollocationSettings(n_intervals=self.n_intervals, path_tolerance=self.path_tolerance)


@dataclass(frozen=True)
class LiangRow:
    """One move: name, duration [s], added time [s], residual peak [m/s²], vibration
    duration [s] (inf: still above the threshold at the end), max path deviation [m]."""

    name: str
    duration: float
    added_time: float
    peak: float
    settle: float
    deviation: float


@dataclass(frozen=True)
class LiangTrace:
    """One move's signal: times [s] and the smoothed vertical residual [m/s²]."""

    name: str
    t: np.ndarray
    accel: np.ndarray


@dataclass(frozen=True)
class LiangResult:
    """The rows, the traces (same order), the threshold [m/s²], the own ZV's mode, the
    collocation solve's status/iterations/time [s], the original's stop time t_f [s]."""

    rows: tuple[LiangRow, ...]
    traces: tuple[LiangTrace, ...]
    threshold: float
    own_frequency: float
    own_damping: float
    collocation_status: str
    collocation_iterations: int
    collocation_time: float
    stop_time: float
    settings: LiangSettings


def vertical_residual(t: np.ndarray, accel: np.ndarray, rotation: np.ndarray,
                      rate: float) -> np.ndarray:
    """World-vertical specific force (rows of accel in the flange frame, `rotation` the
    flange's world rotation at the stop) minus its mean over the last 0.5 s, smoothed by a
    10 ms centred moving average."""
    az = np.asarray(accel, float) @ np.asarray(rotation, float)[2, :]
    az = az - np.mean(az[t >= t[-1] - 0.5])
    w = max(1, int(round(0.01 * rate)))
    return np.convolve(az, np.ones(w) / w, mode='same')


def dominant_frequency(t: np.ndarray, x: np.ndarray, low: float = 5.0) -> float:
    """Frequency [Hz] of the largest spectral peak of x above `low` Hz (Hann window, mean
    removed; ind6's elastic modes start at 7.9 Hz, the servo's settling lies below)."""
    x = (x - np.mean(x)) * np.hanning(x.size)
    n = 8 * x.size
    spec = np.abs(np.fft.rfft(x, n))
    f = np.fft.rfftfreq(n, float(np.median(np.diff(t))))
    spec[f < low] = 0.0
    return float(f[int(np.argmax(spec))])


def _deviation(model, frame: str, ref_t, ref_q, t, q) -> float:
    """max ‖P(t) − KINE(q(t))‖, the reference held at its end after it."""
    qr = np.column_stack([np.interp(t, ref_t, ref_q[:, j]) for j in range(ref_q.shape[1])])
    return float(np.max(np.linalg.norm(flange_path(model, frame, qr)
                                       - flange_path(model, frame, q), axis=1)))


def run_liang2024(settings: LiangSettings = LiangSettings()) -> LiangResult:
    """The four moves and their rows (module docstring)."""
    plant = build_plant(settings.robot)
    frame = 'flange_tip'
    q1 = np.asarray(plant.spec.poses['p1'], dtype=float)
    line = plan_line(plant.model, plant.joint_names, frame, q1, PAPER['p2'], PAPER['speed'],
                     settings.ramp, settings.dt)
    orig = line.trajectory
    tf = float(orig.times[-1])
    L = controller_limits(plant)
    col = optimise(orig, RigidDynamics(plant.model, plant.dyn.B), plant.model,
                   NodeLimits(plant.position_limits, L.velocity_max, L.acceleration_max),
                   CollocationSettings(n_intervals=settings.n_intervals,
                                       path_tolerance=settings.path_tolerance, frame=frame))
    R_stop = flange_pose(plant.model, frame, orig.positions[-1]).rotation

    def run(traj):
        res = run_closed_loop(plant, RunSpec(duration=tf + settings.settle_window,
                                             sensor_rate=settings.sensor_rate, q0=tuple(q1),
                                             trajectory=traj))
        return res.t, vertical_residual(res.t, res.accel, R_stop, settings.sensor_rate)

    t, a_orig = run(orig)
    after = t >= tf
    f_own = dominant_frequency(t[after], a_orig[after])
    modes = plant_modes(plant, orig.positions[-1])
    z_own = min(modes, key=lambda m: abs(m.frequency_hz - f_own)).damping_ratio
    moves = [('original', orig), ('collocation', col.trajectory),
             (f'ZV {PAPER["zv_frequency"]:g} Hz ζ {PAPER["zv_damping"]:g}',
              shapers.apply(shapers.zv(PAPER['zv_frequency'], PAPER['zv_damping']), orig,
                            dt=settings.dt)),
             (f'ZV {f_own:.2f} Hz ζ {z_own:.3f}',
              shapers.apply(shapers.zv(f_own, z_own), orig, dt=settings.dt))]
    peak0 = float(np.max(np.abs(a_orig[after])))
    thr = max(THRESHOLD_FRACTION * peak0, NOISE_FLOOR)
    rows, traces = [], []
    for name, traj in moves:
        tt, a = (t, a_orig) if name == 'original' else run(traj)
        traces.append(LiangTrace(name, tt, a))
        m = tt >= tf
        T = float(traj.times[-1])
        rows.append(LiangRow(name, T, T - tf, float(np.max(np.abs(a[m]))),
                             settling_time(tt, a, thr, tf),
                             _deviation(plant.model, frame, orig.times, orig.positions,
                                        np.asarray(traj.times), np.asarray(traj.positions))))
    return LiangResult(tuple(rows), tuple(traces), thr, f_own, z_own, col.status,
                       col.iterations, col.solve_time, tf, settings)


#: the cases `flexarm cascade --only liang2024` and bench/reproduce.py run: (ramp [s], N) —
#: the paper's N = 12 with the shortest ramps it can follow, and a sharp stop
COMPARISON_CASES = ((0.5, 12), (0.1, 20))


def _change(x: float, ref: float) -> str:
    if not (math.isfinite(x) and math.isfinite(ref)) or ref == 0:
        return 'n/a'
    return f'{100.0 * (x - ref) / ref:+.1f} %'


def run_comparison() -> list[dict[str, str]]:
    """bench/reproduce.py's rows (figure, paper, flexarm, note) from COMPARISON_CASES."""
    results = [run_liang2024(LiangSettings(ramp=r, n_intervals=n))
               for r, n in COMPARISON_CASES]

    def cases(fmt) -> str:
        return '; '.join(f'({"ab"[k]}) N = {res.settings.n_intervals}, ramps '
                         f'{res.settings.ramp:g} s: {fmt(res)}' for k, res in enumerate(results))

    def peak(res) -> str:
        o, c = res.rows[0], res.rows[1]
        return f'{_change(c.peak, o.peak)} ({o.peak:.3f} → {c.peak:.3f} m/s²)'

    def duration(res) -> str:
        o, c = res.rows[0], res.rows[1]
        return (f'{_change(c.settle, o.settle)} ({o.settle:.2f} → {c.settle:.2f} s to < '
                f'{res.threshold:.3f} m/s²)')

    def zv(res) -> str:
        o, z = res.rows[0], res.rows[2]
        return (f'peak {_change(z.peak, o.peak)}, duration {_change(z.settle, o.settle)}, '
                f'{z.added_time:+.3f} s')

    note = ('ind6 barely rings after the stop (its transient dies in ≈ 0.1 s), so (a) is at '
            'the IMU noise; the path tolerance is 2 mm, not the paper\'s 0.5 mm '
            '(docs/collocation.md)')
    return [
        {'figure': 'max residual acceleration, optimised vs original',
         'paper': '−61.62 % (2.71 → 1.04)', 'flexarm': cases(peak), 'note': note},
        {'figure': 'residual vibration duration, optimised vs original',
         'paper': '−70.89 % (1.58 → 0.46 s to < 0.3)', 'flexarm': cases(duration),
         'note': 'threshold 11.1 % of the original peak (the paper\'s 0.3 of 2.71), at least '
                 f'{NOISE_FLOOR} m/s²'},
        {'figure': 'ZV 8 Hz ζ 0.4 vs original: peak, duration, added time',
         'paper': '1.15 (−57.6 %), 0.69 s (−56.3 %), delayed ≈ 0.4 s', 'flexarm': cases(zv),
         'note': 'the ZV adds its half period of the damped 8 Hz mode (0.068 s); the paper '
                 'reports ≈ 0.4 s of delay'},
    ]
