"""Energy conservation of the finite-segment integrator with damping and inputs off."""
from __future__ import annotations

import numpy as np

from .finite_segment_robots import plant_from, tudora3_dict, undamped, without_limits


def _run(q0, dq0, amplitude, seconds=10.0):
    """Start at q0 with joint rates dq0 and the first two clamped modes added to the static
    deflection (peak passive angle `amplitude` rad each); zero torque."""
    p = plant_from(without_limits(undamped(tudora3_dict())))
    p.reset(q0, None)
    e_static = p.energy()
    p.reset(q0, dq0)
    eta, _ = p.elastic_state()
    _, phi = p.linearize(q0).clamped_modes()
    for i in (0, 1):
        eta = eta + amplitude * phi[:, i] / np.abs(phi[:, i]).max()
    p.set_elastic_state(eta)
    e0 = p.energy()
    energies = np.empty(int(round(seconds / 0.002)))
    zero = np.zeros(3)
    for k in range(energies.size):
        p.step_n(0.0005, 4, zero)
        energies[k] = p.energy()
    return e0, e_static, energies


def test_energy_drift_below_0p1_percent_over_10s():
    """Arm hanging (q2 = π/2: stable under gravity, beyond tudora3's joint-2 range, so the
    stops are removed), joints swinging and links vibrating, zero torque, ζ = 0. Drift is
    relative to the total energy of the motion (E0 − E_static at rest, the stricter
    reference) and to the total energy E0."""
    e0, e_static, energies = _run([0.0, np.pi / 2, 0.3], [0.4, 0.3, -0.5], 0.02)
    motion = e0 - e_static
    drift = np.abs(energies - e0).max()
    print(f'E0 {e0:.6f} J, motion energy {motion:.6f} J, max |E − E0| over 10 s '
          f'{drift:.3e} J = {100 * drift / motion:.4f} % of the motion energy, '
          f'{100 * drift / abs(e0):.5f} % of E0')
    assert drift < 1e-3 * motion
