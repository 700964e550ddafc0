"""The one speed parser (plants.units.speed_to_si / speeds_to_si): numbers in m/s,
quantities, strings with units; every speed finite and > 0, errors naming the argument."""
import math
import re

import numpy as np
import pytest

from plants import ParameterError
from plants.units import Q_, speed_to_si, speeds_to_si

MILE = 1609.344          # m, exact (international mile); independent of plants.units.MPH
KMH = 1000 / 3600


def test_mixed_list_of_numbers_strings_and_quantities():
    v = speeds_to_si(["100 mph", 3, Q_(50, "km/h"), np.float64(4.5), "30 ft/s"])
    np.testing.assert_allclose(v, [100 * MILE / 3600, 3.0, 50 * KMH, 4.5, 30 * 0.3048], rtol=1e-14)


def test_scalar_array_and_quantity_array():
    assert speeds_to_si("200 mph").tolist() == pytest.approx([200 * MILE / 3600], rel=1e-14)
    assert speeds_to_si(np.array([1, 2])).dtype == float
    np.testing.assert_allclose(speeds_to_si(Q_([10, 20], "mph")), np.array([10, 20]) * MILE / 3600, rtol=1e-14)
    assert speed_to_si("100 mph") == pytest.approx(100 * MILE / 3600, rel=1e-14)


@pytest.mark.parametrize("value,match", [
    ([], "speeds: expected at least one speed"),
    ([10, 0], r"speeds[1] = 0: must be > 0 m/s"),
    (["-5 mph"], r"speeds[0] = '-5 mph': must be > 0 m/s"),
    ([20, float("nan")], r"speeds[1] = nan: must be finite"),
    (np.array([1.0, -1.0]), r"speeds[1] = -1.0: must be > 0 m/s"),
    (np.array([1.0, np.inf]), r"speeds[1] = inf: must be finite"),
    ([[1, 2]], r"speeds[0] = [1, 2]: expected one speed, got a sequence"),
    ([True], r"speeds[0]: expected a number or a quantity with units, got True"),
    (["100 kg"], r"speeds[0]: '100 kg' has dimension [mass]"),
    (["fast"], r"speeds[0]: cannot read 'fast' as a quantity"),
    (Q_([1, 2], "m"), r"speeds: <Quantity([1 2], 'meter')> has dimension [length], expected a speed"),
])
def test_bad_speeds_name_the_index_value_and_expectation(value, match):
    with pytest.raises(ParameterError, match=re.escape(match)):
        speeds_to_si(value)


@pytest.mark.parametrize("value", [0, -1.0, "0 mph", math.inf])
def test_single_speed_must_be_positive_and_finite(value):
    with pytest.raises(ParameterError, match=r"^V: .*(must be > 0 m/s|must be finite)|^V = .*(must be > 0 m/s|must be finite)"):
        speed_to_si(value, "V")
