"""Integration stability of the finite-segment plant (tudora3) under adversarial inputs.

    .venv/bin/python bench/fs_stability.py [--seconds S] [--scheme shipped|single|both]
                                           [--limits robot|none|both] [--scenario NAME ...]

Drives tudora3 in-process (no DDS) with physically bounded but adversarial inputs and reports,
per scheme (the shipped Newton iteration, or `single`: one correction per step with the Newton
matrix rebuilt every 16 steps whatever the arm does, the scheme before the fix) and per set of
limits (`robot`: the robot file's stops and torque–speed line, `none`: torque limits only):

- bang: every joint at ±its torque limit, switching at 0.5 Hz … 125 Hz (the segment modes);
- spin: a 2 kHz PI velocity servo holding every joint at 6, 12, 20 rad/s;
- delayed_pi: a PI velocity loop whose torque is held 2–40 ms (what overload catch-up does)
  chasing random references up to ±12 rad/s from random configurations;
- elastic: large elastic initial states (±0.05 rad on every passive joint, thousands of µε)
  with random joint rates up to 12 rad/s and zero torque;
- fall: zero torque from the straight horizontal arm (the arm falls and swings freely).

A run *diverges* when the plant raises PlantDivergedError (a non-finite state or an energy
beyond its bound). Per scenario: runs, diverged (first time), fastest joint [rad/s], largest
passive-joint angle [rad] (beyond ≈ 0.1 rad the beam model means little, but the
integration must still hold), the worst energy excess
E(t) − E(0) − W(t) over the input work W = Σ ½ (τ_start + τ_end) · Δq [J] as the
trapezoidal step applies it (≤ 0 up to the integrator's error: damping, stops and the
torque–speed line only remove energy), Newton matrix rebuilds and
probe steps that found the iteration not contracting. Last line:
`fs_stability diverged=<shipped/robot runs diverged> of <runs>`.
"""
from __future__ import annotations

import argparse
import copy
import math
import time

import numpy as np
import yaml

from flexarm_nodes.errors import PlantDivergedError
from flexarm_nodes.models.finite_segment_plant import FiniteSegmentPlant, NewtonSettings
from flexarm_nodes.models.finite_segment_spec import parse_arm
from flexarm_nodes.models.physical_limits import motor_torque
from flexarm_nodes.models.spec import Fields
from flexarm_nodes.paths import robot_file

H = 0.0005          # internal step [s]
SAMPLE = 4          # internal steps per 2 ms sample
Q_RANGE = (np.array([-3.0, -4.0, -2.6]), np.array([3.0, 0.8, 2.6]))


def tudora3(limits: str, scheme: str) -> FiniteSegmentPlant:
    """tudora3 with the robot file's limits ('robot') or torque limits only ('none')."""
    d = yaml.safe_load(robot_file('tudora3').read_text())
    if limits == 'none':
        d = copy.deepcopy(d)
        for j in d['joints']:
            j.pop('stops', None)
            j['actuator'].pop('no_load_speed', None)
    newton = NewtonSettings() if scheme == 'shipped' else NewtonSettings.single_correction()
    return FiniteSegmentPlant(parse_arm(Fields(d, '', 'tudora3.yaml')), newton=newton)


class Run:
    """One run: the plant stepped one internal step at a time with the input work summed."""

    def __init__(self, plant: FiniteSegmentPlant) -> None:
        self.p = plant
        self.work = 0.0
        self.e0 = plant.energy()
        self.excess = -math.inf
        self.vmax = 0.0
        self.diverged: str = ''
        self.eta_hist: list[float] = []

    def sample(self, tau: np.ndarray) -> bool:
        """One 2 ms sample with torque tau held; False once diverged."""
        p = self.p
        start = motor_torque(tau, p.joint_velocities(), p.physical_limits)
        try:
            for _ in range(SAMPLE):
                q0 = p.joint_positions()
                p.step(H, tau)
                end = p.applied_torque()
                self.work += float(0.5 * (start + end) @ (p.joint_positions() - q0))
                start = end
        except PlantDivergedError as err:
            self.diverged = str(err)
            return False
        eta = float(np.max(np.abs(p.elastic_state()[0])))
        self.eta_hist.append(eta)
        self.vmax = max(self.vmax, float(np.max(np.abs(p.joint_velocities()))))
        if len(self.eta_hist) % 25 == 0:
            self.excess = max(self.excess, p.energy() - self.e0 - self.work)
        return True

    def growth(self) -> str:
        """Growth of the passive angles over the last 50 ms before divergence."""
        h = self.eta_hist
        if len(h) < 26 or h[-26] <= 0:
            return ''
        rate = math.log(max(h[-1], 1e-300) / h[-26]) / (25 * SAMPLE * H)
        return f'passive angles ×{h[-1] / h[-26]:.3g} in the last 50 ms ({rate:.0f} /s)'


def _pi(gain_p: float, gain_i: float, hold: float, lim: np.ndarray):
    state = {'next': 0.0, 'i': np.zeros(3), 'tau': np.zeros(3)}

    def law(p: FiniteSegmentPlant, t: float, vref: np.ndarray) -> np.ndarray:
        if t + 1e-12 >= state['next']:
            e = vref - p.joint_velocities()
            state['i'] = np.clip(state['i'] + e * hold, -1.0, 1.0)
            state['tau'] = np.clip(gain_p * e + gain_i * state['i'], -lim, lim)
            state['next'] = t + hold
        return state['tau']
    return law


def scenarios(seconds: float):
    """(scenario, label, set-up(plant) -> torque(plant, t)) triples."""
    out = []
    lim = np.array([60.0, 60.0, 20.0])
    for f in (0.5, 2.5, 4.0, 16.75, 49.3, 61.0, 125.0):
        def bang(p, f=f):
            p.reset([0.0, -0.5, 0.8])
            return lambda p, t: lim * (1.0 if math.sin(2 * math.pi * f * t + 0.3) >= 0 else -1.0)
        out.append(('bang', f'{f:g} Hz', bang))
    for w in (6.0, 12.0, 20.0):
        def spin(p, w=w):
            p.reset([0.0, -0.5, 0.8])
            law = _pi(200.0, 400.0, 0.0005, lim)
            return lambda p, t: law(p, t, np.full(3, w))
        out.append(('spin', f'{w:g} rad/s', spin))
    for seed in range(8):
        def delayed(p, seed=seed):
            rng = np.random.default_rng(seed)
            p.reset(rng.uniform(*Q_RANGE), rng.uniform(-12.0, 12.0, 3))
            eta, _ = p.elastic_state()
            p.set_elastic_state(eta + rng.normal(0.0, 0.01, eta.size))
            hold = float(rng.choice([0.002, 0.02, 0.03, 0.04]))
            law = _pi(rng.uniform(20, 300), rng.uniform(0, 500), hold, lim)
            ref = {'t': 0.0, 'v': np.zeros(3)}

            def torque(p, t):
                if t >= ref['t']:
                    ref['v'] = rng.uniform(-12.0, 12.0, 3)
                    ref['t'] = t + rng.uniform(0.02, 0.5)
                return law(p, t, ref['v'])
            return torque
        out.append(('delayed_pi', f'seed {seed}', delayed))
    for seed in range(4):
        def elastic(p, seed=seed):
            rng = np.random.default_rng(100 + seed)
            p.reset(rng.uniform(*Q_RANGE), rng.uniform(-12.0, 12.0, 3))
            eta, _ = p.elastic_state()
            p.set_elastic_state(eta + rng.uniform(-0.05, 0.05, eta.size))
            return lambda p, t: np.zeros(3)
        out.append(('elastic', f'seed {seed}', elastic))

    def fall(p):
        p.reset([0.0, 0.0, 0.0])
        return lambda p, t: np.zeros(3)
    out.append(('fall', 'from horizontal', fall))
    return out


def run_all(scheme: str, limits: str, seconds: float, only: list[str]) -> tuple[int, int]:
    rows: dict[str, list] = {}
    n_div = n_runs = 0
    for name, label, setup in scenarios(seconds):
        if only and name not in only:
            continue
        p = tudora3(limits, scheme)
        torque = setup(p)
        r = Run(p)
        for k in range(int(round(seconds / (SAMPLE * H)))):
            if not r.sample(torque(p, k * SAMPLE * H)):
                break
        n_runs += 1
        st = p.newton_stats
        rows.setdefault(name, []).append((label, r, st))
        if r.diverged:
            n_div += 1
            print(f'    {scheme}/{limits} {name} {label}: DIVERGED: {r.diverged}; {r.growth()}',
                  flush=True)
    for name, runs in rows.items():
        div = [r for _, r, _ in runs if r.diverged]
        first = min((r.p.t for r in div), default=math.nan)
        vmax = max(r.vmax for _, r, _ in runs)
        eta = max(max(r.eta_hist, default=0.0) for _, r, _ in runs)
        excess = max(r.excess for _, r, _ in runs)
        rebuilds = sum(st.rebuilds for _, _, st in runs)
        unhealthy = sum(st.unhealthy for _, _, st in runs)
        print(f'  {scheme:8s} {limits:6s} {name:11s} {len(runs):4d} {len(div):8d} '
              f'{first:10.3f} {vmax:9.3g} {eta:8.3g} {excess:12.3g} {rebuilds:9d} '
              f'{unhealthy:9d}', flush=True)
    return n_div, n_runs


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=10.0, help='sim seconds per run')
    ap.add_argument('--scheme', choices=('shipped', 'single', 'both'), default='both')
    ap.add_argument('--limits', choices=('robot', 'none', 'both'), default='both')
    ap.add_argument('--scenario', nargs='*', default=[],
                    choices=('bang', 'spin', 'delayed_pi', 'elastic', 'fall'))
    a = ap.parse_args(argv)
    schemes = ('single', 'shipped') if a.scheme == 'both' else (a.scheme,)
    limits = ('none', 'robot') if a.limits == 'both' else (a.limits,)
    print(f'  {"scheme":8s} {"limits":6s} {"scenario":11s} {"runs":>4s} {"diverged":>8s} '
          f'{"first [s]":>10s} {"|v|max":>9s} {"|η|max":>8s} {"E−E0−W [J]":>12s} '
          f'{"rebuilds":>9s} {"unhealthy":>9s}', flush=True)
    shipped = (0, 0)
    w0 = time.perf_counter()
    for s in schemes:
        for lim in limits:
            res = run_all(s, lim, a.seconds, a.scenario)
            if (s, lim) == ('shipped', 'robot'):
                shipped = res
    print(f'({time.perf_counter() - w0:.0f} s)')
    print(f'fs_stability diverged={shipped[0]} of {shipped[1]}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
