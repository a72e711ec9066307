"""The strain feedback's gain schedule (control/strain_feedback.py): the sign of the model's
joint-to-gauge coupling, so a fixed gain never turns into positive feedback."""
import numpy as np
import pytest

from flexarm_msgs_py.values import Wrench
from flexarm_nodes.control.cascade import LawSettings
from flexarm_nodes.control.closed_loop import RunSpec, run_closed_loop
from flexarm_nodes.control.configuration_model import strain_coupling_model
from flexarm_nodes.control.damping import DampingInput
from flexarm_nodes.control.errors import ControlConfigError
from flexarm_nodes.control.strain_feedback import StrainFeedback
from flexarm_nodes.models.registry import build_plant

GAINS = (0.0022, 0, 0, 0, 0, -0.0075)     # [EAMPC] Table 1: k_11 and k_32
FLIPPED = (1.47, -2.12, -1.21)            # forearm folded, q2 past vertical: S_11 flipped


@pytest.fixture(scope='module')
def tudora3():
    return build_plant('tudora3')


def scheduled_law(plant, taper=0.2, pose=None):
    return StrainFeedback(GAINS, 3, 2, static_strain=None,
                          coupling=strain_coupling_model(plant, refresh=0.0),
                          tune_pose=pose, taper=taper)


def test_the_schedule_is_one_at_the_tuning_pose_and_follows_the_couplings_sign(tudora3):
    law = scheduled_law(tudora3)
    np.testing.assert_allclose(law.schedule(np.zeros(3)), np.ones((3, 2)))
    sigma = law.schedule(np.array(FLIPPED))
    s11 = (tudora3.linearize(FLIPPED).strain_per_acceleration()[0, 0]
           / tudora3.linearize(np.zeros(3)).strain_per_acceleration()[0, 0])
    assert s11 < -0.2                      # the coupling really flipped there
    assert sigma[0, 0] == -1.0             # so the gain's sign does
    assert sigma[2, 1] == 1.0              # joint 3 on the forearm: parallel axes, never flips
    # where the coupling vanishes the gain fades linearly (q2 = −π/2, forearm straight)
    fade = law.schedule(np.array([0.0, -np.pi / 2, 0.0]))[0, 0]
    assert abs(fade) < 1e-6
    # pairs with no coupling at the tuning pose are left unscheduled
    assert sigma[1, 0] == 1.0


def test_a_scheduled_law_outputs_nothing_until_the_configuration_is_known(tudora3):
    law = scheduled_law(tudora3)
    out = law.step(0.0, 0.002, DampingInput(strain=np.array([50.0, -20.0])))
    np.testing.assert_array_equal(out.xi, np.zeros(3))
    out = law.step(0.002, 0.002, DampingInput(strain=np.array([60.0, -20.0]),
                                              joints=np.array(FLIPPED)))
    assert out.xi[0] < 0                   # k_11 > 0, δ_1 > 0, σ_11 = −1


def test_bad_schedule_settings_are_rejected(tudora3):
    with pytest.raises(ControlConfigError, match='strain_gain_taper'):
        scheduled_law(tudora3, taper=0.0)
    with pytest.raises(ControlConfigError, match='strain_gain_pose'):
        scheduled_law(tudora3, pose=(0.0, 1.0))


def _late_gauge1(plant, schedule: bool, law: str = 'strain_feedback') -> float:
    spec = RunSpec(duration=3.0, q0=FLIPPED, reference=lambda t: np.zeros(3),
                   law=LawSettings(law=law, strain_gains=GAINS if law != 'off' else (),
                                   strain_gain_schedule=schedule),
                   pulses=((0.2, Wrench('forearm', np.array([0.0, 5.0, 5.0]), np.zeros(3))),))
    r = run_closed_loop(plant, spec)
    return float(np.abs(r.strain[r.t > 2.0, 0]).max())


def test_where_the_coupling_flipped_the_fixed_gain_rings_and_the_scheduled_one_damps(tudora3):
    off = _late_gauge1(tudora3, False, law='off')
    fixed = _late_gauge1(tudora3, False)
    scheduled = _late_gauge1(tudora3, True)
    print(f'plane-1 strain 1.8–2.8 s after a 5 N pulse at {FLIPPED}: law off {off:.1f} µε, '
          f'fixed gains {fixed:.1f} µε, scheduled {scheduled:.1f} µε')
    assert fixed > 10 * off                # positive feedback: rings up (to the gauge limit)
    assert scheduled < 0.5 * off           # the same gains, scheduled: damps
