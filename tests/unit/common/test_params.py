"""ssm_common.params: declaration, validation and flattening of parameter dataclasses."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import pytest

from ssm_common.params import (ParameterError, check_value, flatten, flatten_defaults, from_flat,
                               iter_params, param, replace_flat, spec_table)


@dataclass(frozen=True)
class Inner:
    gain: float = param(0.5, 'a gain', low=0.0, high=2.0, dynamic=True)
    count: int = param(3, 'a count', low=1, high=10)


@dataclass(frozen=True)
class Outer:
    mode: str = param('a', 'a mode', choices=('a', 'b'))
    flag: bool = param(False, 'a flag')
    names: tuple[str, ...] = param(('x',), 'some names')
    inner: Inner = field(default_factory=Inner)

    def check(self) -> None:
        if self.mode == 'b' and self.inner.count < 2:
            raise ParameterError('mode b needs inner.count >= 2')


def test_dotted_names_and_defaults():
    assert flatten_defaults(Outer) == {'mode': 'a', 'flag': False, 'names': ('x',),
                                       'inner.gain': 0.5, 'inner.count': 3}
    assert [p.name for p in iter_params(Outer)] == ['mode', 'flag', 'names', 'inner.gain', 'inner.count']


def test_from_flat_builds_nested_values_and_converts_integers_for_floats():
    obj = from_flat(Outer, {'inner.gain': 1, 'mode': 'b'})
    assert obj.inner.gain == 1.0 and isinstance(obj.inner.gain, float)
    assert obj.mode == 'b'
    assert flatten(obj)['inner.gain'] == 1.0


@pytest.mark.parametrize('name,value,needle', [
    ('inner.gain', math.nan, 'not a finite number'),
    ('inner.gain', math.inf, 'not a finite number'),
    ('inner.gain', 2.5, 'allowed range is [0, 2]'),
    ('inner.gain', 'fast', 'expected a number'),
    ('inner.gain', True, 'expected a number'),
    ('inner.count', 0, 'allowed range is [1, 10]'),
    ('inner.count', 2.5, 'expected an integer'),
    ('mode', 'c', 'not one of a, b'),
    ('flag', 1, 'expected true or false'),
    ('names', 'x', 'expected a list'),
])
def test_bad_values_are_refused_with_the_reason(name, value, needle):
    with pytest.raises(ParameterError) as err:
        from_flat(Outer, {name: value})
    assert needle in str(err.value)
    assert name in str(err.value)


def test_unknown_name_is_refused_and_known_names_listed():
    with pytest.raises(ParameterError, match="unknown parameter 'inner.gian'.*inner.gain"):
        from_flat(Outer, {'inner.gian': 1.0})


def test_cross_field_check_runs():
    with pytest.raises(ParameterError, match='mode b needs'):
        from_flat(Outer, {'mode': 'b', 'inner.count': 1})


def test_replace_flat_keeps_other_values_and_validates():
    obj = from_flat(Outer, {'inner.count': 7})
    new = replace_flat(obj, {'inner.gain': 1.5})
    assert new.inner.count == 7 and new.inner.gain == 1.5
    with pytest.raises(ParameterError):
        replace_flat(obj, {'inner.gain': -1.0})


def test_check_value_of_sequences_checks_each_element():
    p = next(q for q in iter_params(Outer) if q.name == 'names')
    assert check_value(p, ['a', 'b']) == ('a', 'b')
    with pytest.raises(ParameterError, match=r'names\[1\]'):
        check_value(p, ['a', 3])


def test_spec_table_rows_have_range_and_unit():
    rows = {r[0]: r for r in spec_table(Outer)}
    assert rows['inner.gain'][2] == '[0, 2]'
    assert 'dynamic' in rows['inner.gain'][4]
    assert rows['mode'][2] == 'a / b'
