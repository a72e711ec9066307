"""Parameter specs: every rejection names the parameter, the value and the accepted range."""
from flexarm_nodes.nodes.params import ParamSpec


def test_float_range_rejection_names_value_and_range():
    spec = ParamSpec('sensor_rate', 500.0, 'sensor sample rate', unit='Hz', low=1.0, high=5000.0)
    assert spec.reason(500.0) is None
    assert spec.reason(500) is None  # integers are accepted for floats
    why = spec.reason(0.5)
    assert 'sensor_rate = 0.5' in why and '[1, 5000]' in why and 'Hz' in why


def test_non_finite_and_wrong_type():
    spec = ParamSpec('gain', 1.0, 'gain', low=0.0)
    assert 'finite' in spec.reason(float('nan'))
    assert 'expected float' in spec.reason('fast')
    assert 'expected float' in spec.reason(True)


def test_choices_and_custom_check():
    spec = ParamSpec('clock_mode', 'realtime', 'clock', choices=('realtime', 'lockstep'))
    assert 'one of realtime, lockstep' in spec.reason('fast')
    even = ParamSpec('n', 2, 'count', check=lambda v: None if v % 2 == 0 else 'must be even')
    assert even.reason(4) is None
    assert 'must be even' in even.reason(3)
