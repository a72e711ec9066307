"""[DelayKF] on fem_link with the external disturbance at each place it could enter: the
hub torque, the PZT's own channel, a force at the tip (`control/disturbance_inputs.py`).

What the paper says about the disturbance (§2.1, §2.3, §5.2, §5.4): it is an external
*torque* (the work of a non-conservative torque enters Lagrange's equations; the flexible
equation is written "subject to motor torque"); the delay study of §5.2 uses a "harmonic
excitation containing random white noise"; the hybrid-vs-feedback comparison of §5.4 a
"multifrequency torque excitation" holding the first two resonance frequencies. The
sample time ΔT and the amplitudes are not in the surviving text.

Shapes here: ``two_tone`` = a (sin 2πf₁t + sin 2πf₂t) at the first two free resonances;
``two_tone_noise`` = the same plus zero-mean white noise of std `noise_ratio`·a, drawn once
per sample and held (band-limited by the hold to the Nyquist rate). The RMS ratio is the
tip acceleration's RMS with lqr_hybrid over the one without control, after `settle` s.

Reading of the claims (`verdict`): the delay claim "10 % → 4 %" counts as reproduced for an
input and ΔT when the hybrid's ratio with the noisy harmonic is within ±50 % of 10 % at 0 ΔT
and of 4 % at 3 ΔT; the feed-forward claim "10 % → 3.8 %" when, with the two-tone excitation
at the paper's chosen delay 3 ΔT (§5.3), feedback alone is within ±50 % of 10 % and the
hybrid within ±50 % of 3.8 %.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from flexarm_nodes.control.cascade import LawSettings
from flexarm_nodes.control.closed_loop import RunSpec, rms_ratio, run_closed_loop
from flexarm_nodes.control.disturbance_inputs import DISTURBANCE_INPUTS, DISTURBANCE_UNITS
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models.registry import build_plant
from flexarm_studies.paper_runs import DELAYKF_FIGURES, fem_estimator_settings

SHAPES = ('two_tone', 'two_tone_noise')
_TOLERANCE = 0.5          # ±50 % of the paper's figure counts as reproduced (docstring)
_RATE_REFERENCE = 0.01    # the estimator's disturbance_rate_std is tuned for 0.01 (N·m)
_PAPER_DELAY = 3          # λ = 3 ΔT, the delay [DelayKF] §5.3 settles on


@dataclass(frozen=True)
class DisturbanceStudySettings:
    """The study's grid and excitation.

    inputs: where the disturbance enters (`disturbance_inputs.DISTURBANCE_INPUTS`).
    amplitudes: per input, the amplitude a of each tone in that input's unit (N·m, V, N);
    the same order as `inputs`. The hub-torque 0.01 N·m is `flexarm cascade`'s; 10 V in the
    PZT channel and 0.01 N at the tip give tip accelerations of the same order.
    noise_ratio: white-noise std / a for the `two_tone_noise` shape.
    delays: input delays h [samples]; sample_times: ΔT [s] (the paper's is lost: 2 ms is the
    robot's sensor period, 5 ms the value at which `flexarm cascade` saw the delay help).
    q0, r: LQR weights Q = q0·I, R = r; duration, settle [s]; seed: the noise's seed.
    The estimator is `paper_runs.fem_estimator_settings` at ΔT, its random-walk intensity
    scaled by a / 0.01 (it is tuned for the 0.01 N·m hub torque).
    """

    inputs: tuple[str, ...] = DISTURBANCE_INPUTS
    amplitudes: tuple[float, ...] = (0.01, 10.0, 0.01)
    noise_ratio: float = 0.5
    delays: tuple[int, ...] = (0, 1, 2, 3, 4, 5, 6)
    sample_times: tuple[float, ...] = (0.002, 0.005)
    q0: float = 1e10
    r: float = 1.0
    duration: float = 4.0
    settle: float = 0.5
    seed: int = 0

    def __post_init__(self) -> None:
        bad = [w for w in self.inputs if w not in DISTURBANCE_INPUTS]
        if not self.inputs or bad:
            raise ConfigError(f'inputs = {list(self.inputs)}: expected one or more of '
                              + ', '.join(DISTURBANCE_INPUTS))
        if len(self.amplitudes) != len(self.inputs) or not all(
                np.isfinite(a) and a > 0 for a in self.amplitudes):
            raise ConfigError(f'amplitudes = {list(self.amplitudes)}: expected '
                              f'{len(self.inputs)} values > 0 (one per input)')
        if not (np.isfinite(self.noise_ratio) and 0 <= self.noise_ratio <= 10):
            raise ConfigError(f'noise_ratio = {self.noise_ratio}: expected 0..10')
        if not self.delays or any(int(h) != h or not 0 <= h <= 20 for h in self.delays):
            raise ConfigError(f'delays = {list(self.delays)}: expected integers 0..20')
        if not self.sample_times or any(not (1e-4 <= t <= 0.05) for t in self.sample_times):
            raise ConfigError(f'sample_times = {list(self.sample_times)}: expected values '
                              'in 0.0001..0.05 s')
        if not (np.isfinite(self.q0) and self.q0 > 0 and np.isfinite(self.r) and self.r > 0):
            raise ConfigError(f'q0 = {self.q0}, r = {self.r}: both must be > 0')
        if not (0 <= self.settle < self.duration <= 60):
            raise ConfigError(f'duration = {self.duration} s, settle = {self.settle} s: '
                              'expected 0 <= settle < duration <= 60')


@dataclass(frozen=True)
class DisturbanceRow:
    """One closed-loop run: RMS ratio of the tip acceleration and the peak PZT voltage."""

    excitation_input: str
    sample_time: float          # ΔT [s]
    shape: str
    h: int                      # input delay [samples]
    feedforward: bool
    oracle: bool                # the law was given the true modal state and disturbance
    ratio: float
    peak_voltage: float         # [V]


@dataclass(frozen=True)
class Verdict:
    """Whether an (input, ΔT) reproduces the paper's two claims (module docstring)."""

    excitation_input: str
    sample_time: float
    delay_ratios: tuple[float, float]         # hybrid, noisy harmonic: (0 ΔT, 3 ΔT)
    feedforward_ratios: tuple[float, float]   # two-tone, 3 ΔT: (feedback only, hybrid)
    oracle_feedforward: tuple[float, float]   # same at 0 ΔT, true state and disturbance
    delay_reproduced: bool
    feedforward_reproduced: bool


def excitation(shape: str, freqs: Sequence[float], amplitude: float, *, noise_ratio: float = 0.5,
               dt: float = 0.002, duration: float = 4.0, seed: int = 0
               ) -> Callable[[float], np.ndarray]:
    """d(t) (one value, the input's unit) of `shape` (module docstring); the noise sample of
    t is the one drawn for sample floor(t/dt). Raises ConfigError for an unknown shape."""
    if shape not in SHAPES:
        raise ConfigError(f'shape = {shape!r}: expected one of ' + ', '.join(SHAPES))
    f = np.asarray(freqs, dtype=float)
    noise = np.zeros(int(np.ceil(duration / dt)) + 2)
    if shape == 'two_tone_noise':
        noise = noise_ratio * amplitude * np.random.default_rng(seed).standard_normal(noise.size)

    def d(t: float) -> np.ndarray:
        k = min(int(np.floor(t / dt + 1e-9)), noise.size - 1)
        return np.array([amplitude * float(np.sum(np.sin(2 * np.pi * f * t))) + noise[k]])
    return d


def n_runs(s: DisturbanceStudySettings) -> int:
    """Closed-loop runs of `run_study` (for a progress bar)."""
    per = 1 + 2 * len(s.delays)                 # off + (ff off, on) per delay, per shape
    return len(s.inputs) * len(s.sample_times) * (2 * per + 4)   # + 4 oracle runs


def run_study(s: DisturbanceStudySettings = DisturbanceStudySettings(),
              progress: Callable[[int, str], None] | None = None) -> list[DisturbanceRow]:
    """Every (input, ΔT, shape, h, feed-forward) run, plus (two-tone) the law given the true
    modal state and the true disturbance (`RunSpec.state_oracle`, `disturbance_oracle`) at 0
    and 3 ΔT with and without K_f: what the actuator geometry allows without the estimator's
    loss. `progress(done, note)` after each run."""
    from flexarm_nodes.estimation.modal import modal_model

    plant = build_plant('fem_link')
    freqs = modal_model(plant.linearize()).freqs_hz[:2]
    rows: list[DisturbanceRow] = []
    counter = [0]

    def tick(note: str) -> None:
        counter[0] += 1
        if progress is not None:
            progress(counter[0], note)
    for where, amp in zip(s.inputs, s.amplitudes):
        for dt in s.sample_times:
            for shape in SHAPES:
                rows += _case(plant, s, _Case(where, amp, dt, shape), freqs, tick)
    return rows


@dataclass(frozen=True)
class _Case:
    where: str
    amplitude: float
    dt: float
    shape: str


def _case(plant, s: DisturbanceStudySettings, c: _Case, freqs, tick) -> list[DisturbanceRow]:
    """The runs of one (input, ΔT, shape): off, then lqr_hybrid over h with and without K_f
    (+ the oracle runs for two_tone)."""
    base_est = fem_estimator_settings()
    est = replace(base_est, dt=c.dt, disturbance_rate_std=base_est.disturbance_rate_std
                  * c.amplitude / _RATE_REFERENCE)
    exc = excitation(c.shape, freqs, c.amplitude, noise_ratio=s.noise_ratio, dt=c.dt,
                     duration=s.duration, seed=s.seed)
    base = dict(duration=s.duration, excitation=exc, pi_enabled=False,
                sensor_rate=1.0 / c.dt, excitation_input=c.where)
    off = run_closed_loop(plant, RunSpec(**base))
    tag = f'{c.where} {1e3 * c.dt:g} ms {c.shape}'
    tick(tag + ' off')
    m = off.t >= s.settle
    grid = [(h, ff, False) for h in s.delays for ff in (False, True)]
    if c.shape == 'two_tone':
        grid += [(h, ff, True) for h in sorted({0, _PAPER_DELAY}) for ff in (False, True)]
    rows = []
    for h, ff, oracle in grid:
        res = run_closed_loop(plant, RunSpec(
            **base, disturbance_oracle=oracle, state_oracle=oracle, law=LawSettings(
                law='lqr_hybrid', lqr_q0=s.q0, lqr_r=s.r, lqr_delay_steps=h,
                feedforward=ff, estimator=est)))
        tick(f'{tag} h={h}')
        rows.append(DisturbanceRow(c.where, c.dt, c.shape, h, ff, oracle,
                                   rms_ratio(res.accel[m, 1], off.accel[m, 1]),
                                   float(np.max(np.abs(res.pzt)))))
    return rows


def reach_residuals(s: DisturbanceStudySettings) -> dict[tuple[str, float], float]:
    """Per (input, ΔT), ‖Γ_f − Γ̄K_f‖ / ‖Γ_f‖ at 0 ΔT delay: the share of the disturbance's
    modal input that K_f = Γ̄⁺Γ_f cannot cancel through the one PZT."""
    from flexarm_nodes.control.cascade import build_law
    from flexarm_nodes.control.disturbance_inputs import design_model, disturbance_vector
    from flexarm_nodes.control.lqr import feedforward_residual

    plant = build_plant('fem_link')
    lm = plant.linearize()
    out = {}
    for where in s.inputs:
        for dt in s.sample_times:
            est = replace(fem_estimator_settings(), dt=dt)
            law = build_law(LawSettings(law='lqr_hybrid', lqr_q0=s.q0, lqr_r=s.r,
                                        estimator=est),
                            design_model(lm, disturbance_vector(plant, lm, where)), 1)
            out[(where, dt)] = float(feedforward_residual(law.delay.Gamma_bar,
                                                          law.dm.Gamma_f))
    return out


def find(rows: Sequence[DisturbanceRow], where: str, dt: float, shape: str, h: int,
         ff: bool, oracle: bool = False) -> float:
    """The ratio of one run (nan if the grid did not hold it)."""
    for r in rows:
        if (r.excitation_input, r.shape, r.h, r.feedforward, r.oracle) == \
                (where, shape, h, ff, oracle) and abs(r.sample_time - dt) < 1e-12:
            return r.ratio
    return float('nan')


def _near(value: float, paper: float) -> bool:
    return bool(np.isfinite(value) and abs(value - paper) <= _TOLERANCE * paper)


def verdicts(rows: Sequence[DisturbanceRow]) -> list[Verdict]:
    """One Verdict per (input, ΔT) in `rows` (module docstring for the criteria)."""
    out = []
    keys = sorted({(r.excitation_input, r.sample_time) for r in rows},
                  key=lambda k: (DISTURBANCE_INPUTS.index(k[0]), k[1]))
    for where, dt in keys:
        d0 = find(rows, where, dt, 'two_tone_noise', 0, True)
        d3 = find(rows, where, dt, 'two_tone_noise', _PAPER_DELAY, True)
        fb = find(rows, where, dt, 'two_tone', _PAPER_DELAY, False)
        hy = find(rows, where, dt, 'two_tone', _PAPER_DELAY, True)
        orc = (find(rows, where, dt, 'two_tone', 0, False, True),
               find(rows, where, dt, 'two_tone', 0, True, True))
        out.append(Verdict(where, dt, (d0, d3), (fb, hy), orc,
                           _near(d0, DELAYKF_FIGURES['delay_0'])
                           and _near(d3, DELAYKF_FIGURES['delay_3']),
                           _near(fb, DELAYKF_FIGURES['delay_0'])
                           and _near(hy, DELAYKF_FIGURES['hybrid'])))
    return out


def study_lines(rows: Sequence[DisturbanceRow], s: DisturbanceStudySettings) -> list[str]:
    """The study as text: per input and ΔT the hybrid over h (noisy harmonic), feedback only
    and hybrid over h (two-tone), the oracle runs, then the verdicts."""
    pct = lambda v: f'{100 * v:.1f}'                     # noqa: E731
    hs = ' / '.join(str(h) for h in s.delays)
    lines = [f'[DelayKF] / fem_link: RMS(tip accel) lqr_hybrid / off, Q0 = {s.q0:g}, '
             f'R = {s.r:g}, tones at the first two free resonances, delay {hs} dT',
             f'  paper: {pct(DELAYKF_FIGURES["delay_0"])} % at 0 dT -> '
             f'{pct(DELAYKF_FIGURES["delay_3"])} % at 3 dT (harmonic + white noise); '
             f'feedback only 10 % -> hybrid {pct(DELAYKF_FIGURES["hybrid"])} % (two-tone)']
    reach = reach_residuals(s)
    for where, amp in zip(s.inputs, s.amplitudes):
        unit = DISTURBANCE_UNITS[where]
        for dt in s.sample_times:
            def series(shape, ff, where=where, dt=dt):
                return ' / '.join(pct(find(rows, where, dt, shape, h, ff)) for h in s.delays)
            peaks = [r.peak_voltage for r in rows if r.excitation_input == where
                     and abs(r.sample_time - dt) < 1e-12 and not r.oracle]
            lines.append(f'  {where} ({amp:g} {unit} per tone), dT = {1e3 * dt:g} ms '
                         f'(peak {max(peaks, default=float("nan")):.0f} V; at 0 dT '
                         f'{100 * reach[(where, dt)]:.2f} % of its modal input is out of '
                         "the PZT's reach):")
            lines.append(f'    harmonic + noise, hybrid:    {series("two_tone_noise", True)} %')
            lines.append(f'    two-tone, feedback only:     {series("two_tone", False)} %')
            lines.append(f'    two-tone, hybrid:            {series("two_tone", True)} %')
            o = [pct(find(rows, where, dt, 'two_tone', h, ff, True)) for h in (0, 3)
                 for ff in (False, True)]
            lines.append(f'    two-tone, true state + true disturbance: feedback only / '
                         f'hybrid {o[0]} / {o[1]} % at 0 dT, {o[2]} / {o[3]} % at 3 dT')
    for v in verdicts(rows):
        lines.append(f'  {v.excitation_input}, dT = {1e3 * v.sample_time:g} ms: delay claim '
                     f'{"REPRODUCED" if v.delay_reproduced else "not reproduced"} '
                     f'({pct(v.delay_ratios[0])} -> {pct(v.delay_ratios[1])} %), feed-forward '
                     f'claim {"REPRODUCED" if v.feedforward_reproduced else "not reproduced"} '
                     f'({pct(v.feedforward_ratios[0])} -> {pct(v.feedforward_ratios[1])} % '
                     f'at 3 dT; true state and disturbance at 0 dT {pct(v.oracle_feedforward[0])}'
                     f' -> {pct(v.oracle_feedforward[1])} %)')
    return lines
