"""Settings-field metadata → parameter rows and back (flexarm_nodes/parameters.py)."""
from __future__ import annotations

from dataclasses import dataclass, field

import pytest

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.parameters import build, field_range, param, settings_values, specs


@dataclass(frozen=True)
class Demo:
    rate: float = field(default=500, metadata=param('rate', 'Hz', low=1.0, high=5000.0))
    gains: tuple[float, ...] = field(default=(), metadata=param('gains', 'V', low=0.0))
    names: tuple[str, ...] = field(default=('a',), metadata=param('names', read_only=True))
    u_max: tuple[float, ...] = field(default=(0.5, 0.5), metadata=param(
        'bound', 'rad/s', uniform=True))
    damping: float = field(default=1.0, metadata=param('ζ', '', name='pi_damping',
                                                        group='pi'))
    hidden: int = 3


def test_rows_take_name_type_and_default_from_the_field():
    rows = {r.name: r for r in specs(Demo)}
    assert list(rows) == ['rate', 'gains', 'names', 'u_max', 'pi_damping']
    assert rows['rate'].default == 500.0 and isinstance(rows['rate'].default, float)
    assert rows['gains'].default == [] and rows['gains'].array_type == 'double'
    assert rows['names'].default == ['a'] and rows['names'].read_only
    assert rows['u_max'].default == 0.5          # uniform: one value for every joint
    assert rows['pi_damping'].field == 'damping'
    assert [r.name for r in specs(Demo, 'pi')] == ['pi_damping']


def test_build_and_values_are_inverse():
    s = build(Demo, {'rate': 100.0, 'gains': [1.0, 2.0], 'pi_damping': 0.7, 'u_max': 0.2})
    assert s == Demo(rate=100.0, gains=(1.0, 2.0), damping=0.7, u_max=0.2)
    assert settings_values(Demo())['gains'] == [] and settings_values(Demo())['u_max'] == 0.5


def test_list_entries_are_range_checked_and_finite():
    gains = next(r for r in specs(Demo) if r.name == 'gains')
    assert gains.reason([0.0, 1.0]) is None
    assert 'entries must be in [0, inf] V' in gains.reason([-1.0])
    assert 'finite' in gains.reason([float('nan')])


def test_a_uniform_field_needs_equal_default_entries():
    @dataclass(frozen=True)
    class Bad:
        u: tuple[float, ...] = field(default=(1.0, 2.0), metadata=param('u', 'm', uniform=True))

    with pytest.raises(ConfigError, match='equal default entries'):
        specs(Bad)


def test_field_range_is_the_declared_range():
    assert field_range(Demo, 'rate') == (1.0, 5000.0)
    assert field_range(Demo, 'damping') == (float('-inf'), float('inf'))


def test_check_ranges_reads_the_declared_ranges():
    """parameters.check_ranges: a core validates its settings against the metadata's ranges
    (one place for a range), integers where the default is one, a one-line reason."""
    from dataclasses import dataclass, field

    import pytest as _pytest

    from flexarm_nodes.errors import ConfigError
    from flexarm_nodes.parameters import check_ranges, param

    @dataclass(frozen=True)
    class S:
        rate: float = field(default=10.0, metadata=param('a rate', 'Hz', low=1.0, high=100.0))
        n: int = field(default=3, metadata=param('a count', '', low=1, high=5))

    check_ranges(S())
    for kw, why in ((dict(rate=0.5), 'rate = 0.5: expected a number in [1, 100] Hz'),
                    (dict(n=2.5), 'n = 2.5: expected an integer in [1, 5]'),
                    (dict(rate=True), 'rate = True'), (dict(rate=float('inf')), 'rate = inf')):
        with _pytest.raises(ConfigError, match=why.replace('[', r'\[').replace(']', r'\]')):
            check_ranges(S(**kw))
