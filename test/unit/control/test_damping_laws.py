"""Damping laws: strain feedback ([EAMPC] eq. 1), L-type PZT ([OptPZT]), off; filters."""
import numpy as np
import pytest

from flexarm_nodes.control.damping import DampingInput, OffLaw
from flexarm_nodes.control.errors import ControlConfigError
from flexarm_nodes.control.filters import FilteredDifferentiator, HighPass
from flexarm_nodes.control.pzt_velocity import PztVelocityFeedback, collocated_sign
from flexarm_nodes.control.strain_feedback import StrainFeedback

from ...support.reference_plant import LinearModelPlant, hub_beam_model


def test_highpass_removes_offset_and_passes_vibration():
    hp, dt = HighPass(0.2), 0.002
    t = np.arange(0, 20, dt)
    x = 150.0 + 10 * np.sin(2 * np.pi * 4 * t)
    y = np.array([hp.step([v], dt)[0] for v in x])
    tail = y[-2000:]
    assert abs(tail.mean()) < 0.1
    # gain at 4 Hz: |H| = ωτ / sqrt(1 + (ωτ)²) ≈ 0.9988
    assert np.max(np.abs(tail)) == pytest.approx(10 * 0.9988, rel=0.01)


def test_differentiator_of_ramp_is_slope():
    d, dt = FilteredDifferentiator(50.0), 0.002
    out = [d.step([3.0 * k * dt], dt)[0] for k in range(500)]
    assert out[-1] == pytest.approx(3.0, rel=1e-6)


def test_strain_feedback_is_gain_times_zero_mean_strain():
    law = StrainFeedback([0.0022, 0.0, 0.0, 0.0, 0.0, -0.0075], n_joints=3, n_gauges=2,
                         highpass_hz=0.0)
    dt = 0.002
    law.step(0, dt, DampingInput(strain=np.array([5.0, 80.0])))       # offsets
    out = law.step(dt, dt, DampingInput(strain=np.array([15.0, 70.0])))
    assert out.xi == pytest.approx([0.0022 * 10.0, 0.0, -0.0075 * -10.0])
    with pytest.raises(ControlConfigError, match='3x2'):
        law.set_gains([1.0, 2.0])


def test_pzt_law_saturates_and_opposes_strain_rate():
    law = PztVelocityFeedback([2.0], n_pzt=1, n_gauges=1, voltage_limit=150.0)
    dt = 0.002
    law.step(0, dt, DampingInput(strain=np.array([0.0])))
    v = law.step(dt, dt, DampingInput(strain=np.array([0.01]))).pzt[0]
    assert v < 0
    big = law.step(2 * dt, dt, DampingInput(strain=np.array([100.0]))).pzt[0]
    assert big == -150.0 and law.saturated_steps == 1


def test_pzt_law_damps_the_reference_beam():
    lm = hub_beam_model()
    sign = collocated_sign(lm)

    def decay(gain):
        p = LinearModelPlant(lm)
        p.reset()
        p.set_elastic_state([1e-3, 0.0])
        law = PztVelocityFeedback([gain], 1, 1, derivative_cutoff_hz=100.0)
        dt, peak = 0.002, []
        for k in range(int(3.0 / dt)):
            V = law.step(k * dt, dt, DampingInput(strain=p.strain())).pzt
            # the joint held by a stiff velocity loop: clamp it with a large torque
            p.step(dt, -50.0 * p.joint_velocities(), V)
            peak.append(abs(p.strain()[0]))
        return max(peak[-250:])

    assert decay(sign * 40.0) < 0.5 * decay(0.0)
    assert decay(-sign * 40.0) > decay(0.0)


def test_off_law_outputs_zero():
    out = OffLaw(3, 0).step(0.0, 0.002, DampingInput(strain=np.ones(2)))
    assert np.all(out.xi == 0) and out.pzt.size == 0


def test_strain_feedback_removes_the_models_static_strain_before_its_high_pass():
    """A slow move whose strain is purely the static (gravity) strain gives ξ = 0 with the
    static model; the high-pass alone lets the configuration-dependent strain through."""
    from flexarm_nodes.control.damping import DampingInput
    from flexarm_nodes.control.strain_feedback import StrainFeedback

    def eps_s(q):
        return np.array([0.0, 400.0 * np.cos(q[1] + q[2])])

    gains = (0.0022, 0.0, 0.0, 0.0, 0.0, -0.0075)
    with_model = StrainFeedback(gains, 3, 2, highpass_hz=0.2, static_strain=eps_s)
    high_pass_only = StrainFeedback(gains, 3, 2, highpass_hz=0.2)
    dt, peak = 0.002, [0.0, 0.0]
    for k in range(1500):                       # joint 3 through 1.5 rad in 3 s
        q = np.array([0.0, -0.8, 1.6 - 0.5 * k * dt])
        inp = DampingInput(strain=eps_s(q), joints=q)
        peak[0] = max(peak[0], np.max(np.abs(with_model.step(k * dt, dt, inp).xi)))
        peak[1] = max(peak[1], np.max(np.abs(high_pass_only.step(k * dt, dt, inp).xi)))
    assert peak[0] < 1e-9 and peak[1] > 0.3


def test_strain_feedback_restarts_its_high_pass_when_the_configuration_becomes_known():
    """A damping node that joins before its first joint_states runs on the high-pass alone;
    when q becomes known, the compensation starts without a kick (filter restarted)."""
    from flexarm_nodes.control.damping import DampingInput
    from flexarm_nodes.control.strain_feedback import StrainFeedback

    def eps_s(q):
        return np.array([0.0, 400.0 * np.cos(q[1] + q[2])])

    law = StrainFeedback((0.0022, 0.0, 0.0, 0.0, 0.0, -0.0075), 3, 2, highpass_hz=0.2,
                         static_strain=eps_s)
    q = np.array([0.0, -0.8, 1.6])
    peak = 0.0
    for k in range(400):
        inp = DampingInput(strain=eps_s(q), joints=None if k < 100 else q)
        peak = max(peak, float(np.max(np.abs(law.step(k * 0.002, 0.002, inp).xi))))
    assert peak < 1e-9
