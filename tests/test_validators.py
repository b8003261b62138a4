"""The one validation dialect (edt_validation): each validator's boundary, the message style and
the typing of YAML values, against the rules written out here (issue 15)."""

import math
from datetime import datetime, timezone

import numpy as np
import pytest

from edt_validation.typed import WrongType, typed
from edt_validation.validators import (at_least, count, finite_non_negative, finite_number,
                                       finite_positive, fraction, non_negative, one_of, positive,
                                       positive_or_infinite, refusal, require, within)

INF, NAN = math.inf, math.nan


@pytest.mark.parametrize("check, allowed, refused, message", [
    (finite_number, [0, -1.5, 1e308], [INF, -INF, NAN, True, "1", None],
     "must be a finite number"),
    (finite_positive, [5e-324, 1, 1e308], [0, -0.0, -1, INF, NAN, True, "1"],
     "must be a finite number > 0"),
    (finite_non_negative, [0, -0.0, 2.5], [-1e-300, INF, NAN, False],
     "must be a finite number >= 0"),
    (positive_or_infinite, [1e-300, INF], [0, -INF, NAN, True],
     "must be a number > 0 (inf allowed)"),
    (count, [1, 7, np.int64(3)], [0, -1, 1.0, True, np.float64(2.0)], "must be an integer >= 1"),
    (positive, [1e-300, INF], [0, -1, NAN], "must be > 0"),
    (non_negative, [0, INF], [-1e-300, NAN], "must be >= 0"),
    (fraction, [1e-9, 1], [0, 1.0000001, NAN], "must be in (0, 1]"),
    (within(2, 8), [2, 8, 5.5], [1.999, 8.001, NAN], "must be in [2, 8]"),
    (at_least(1e-6, "inf turns the bound off"), [1e-6, INF], [0, NAN],
     "must be >= 1e-06 (inf turns the bound off)"),
    (one_of(("rk4", "generalized_alpha")), ["rk4"], ["RK4", "", None],
     "must be one of rk4, generalized_alpha"),
])
def test_each_validator_allows_its_range_and_says_what_is_allowed(check, allowed, refused,
                                                                  message):
    assert [check(value) for value in allowed] == [None] * len(allowed)
    assert [check(value) for value in refused] == [message] * len(refused)


def test_refusals_say_where_what_and_what_is_allowed_on_one_line():
    assert refusal("tether.length_m", -5.0, "must be > 0", "--set tether.length_m=-5") == \
        "--set tether.length_m=-5: tether.length_m = -5.0: must be > 0"
    assert refusal("length_m", "a\nb", "must be a finite number") == \
        "length_m = 'a\\nb': must be a finite number"
    assert len(refusal("x", "y" * 10_000, "must be short")) < 100  # a huge value is elided
    with pytest.raises(KeyError, match="dwell_s = -1: must be a finite number >= 0"):
        require(-1, finite_non_negative, "dwell_s", KeyError)
    assert require(2.0, finite_positive, "dwell_s", KeyError) == 2.0


@pytest.mark.parametrize("value, kind, whole_floats, expected", [
    (5, float, False, 5.0), (10 ** 400, float, False, INF), (-10 ** 400, float, False, -INF),
    ("131e9", float, False, 131e9), ("1e-3", float, False, 1e-3), (20.0, int, True, 20),
    (datetime(2024, 1, 1, tzinfo=timezone.utc), str, False, "2024-01-01T00:00:00+00:00"),
    (True, bool, False, True), ("ancf", str, False, "ancf"), (3, int, False, 3),
])
def test_yaml_values_a_field_takes(value, kind, whole_floats, expected):
    result = typed(value, kind, whole_floats)
    assert result == expected and type(result) is kind


@pytest.mark.parametrize("value, kind, whole_floats", [
    (True, float, False), (False, int, False), (1, bool, False), ("abc", float, False),
    (20.0, int, False), (20.5, int, True), (5, str, False), (None, float, False),
    ([1.0], float, False),
])
def test_yaml_values_a_field_refuses(value, kind, whole_floats):
    with pytest.raises(WrongType):
        typed(value, kind, whole_floats)
