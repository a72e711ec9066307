"""SimConfig: sample grid and one-line rejections naming the field."""
import pytest

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.sim.config import SimConfig


def test_default_grid_is_four_internal_steps_per_500_hz_sample():
    c = SimConfig()
    assert c.period_ns == 2_000_000
    assert c.substeps == 4
    assert c.internal_dt == pytest.approx(1 / 2000)


def test_internal_rate_is_at_least_the_requested_rate():
    c = SimConfig(internal_rate=2500.0, sensor_rate=1000.0)
    assert c.substeps == 3  # 3 kHz >= 2.5 kHz, samples on internal steps
    assert 1 / c.internal_dt >= 2500.0


@pytest.mark.parametrize('kwargs, field', [
    ({'internal_rate': 1000.0}, 'internal_rate'),
    ({'sensor_rate': 5000.0}, 'sensor_rate'),
    ({'sensor_rate': float('nan')}, 'sensor_rate'),
    ({'command_timeout': -1.0}, 'command_timeout'),
    ({'stale_behavior': 'coast'}, 'stale_behavior'),
    ({'disturbance_duration': 0.0}, 'disturbance_duration'),
    ({'seed': -3}, 'seed'),
])
def test_bad_settings_name_the_field(kwargs, field):
    with pytest.raises(ConfigError, match=f'^{field} = '):
        SimConfig(**kwargs)
