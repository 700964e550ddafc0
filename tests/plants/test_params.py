"""VehicleParams: presets in thesis units, derived constants, validation messages."""
import dataclasses
import math
import warnings

import pytest

import plants
from plants import ParameterError, PlausibilityWarning, VehicleParams
from conftest import FT, INCH, MPH

SLUG = 14.593902937206364  # kg, = 1 lbf·s²/ft


def test_baseline_converted_from_table_3_5(baseline):
    # independent hand conversions of Table 3-5 (1 slug = 14.5939 kg, 1 in = 0.0254 m)
    assert baseline.m_b == pytest.approx(684.05 * SLUG, rel=1e-12)
    assert baseline.I_b == pytest.approx(1.591e6 * SLUG * INCH**2, rel=1e-12)
    assert baseline.L == pytest.approx(25 * FT, rel=1e-12)
    assert baseline.K_c == pytest.approx(4.834e4 * SLUG, rel=1e-12)    # slug/s² = kg/s² = N/m
    assert baseline.f == pytest.approx(2.896e6 * 4.4482216152605, rel=1e-12)
    assert baseline.K_L == 0.0


def test_riw_and_example_presets(baseline, riw_baseline, example_vehicle):
    assert riw_baseline.K_L == pytest.approx(3.8367e4 * SLUG, rel=1e-12)
    assert example_vehicle.B_b == pytest.approx(1.626e7 * SLUG * INCH**2, rel=1e-12)
    # the example vehicle differs from the baseline only in B_b (§8.1)
    diff = {k for k, v in baseline.to_dict().items() if example_vehicle.to_dict()[k] != v}
    assert diff == {"B_b"}
    # B_b = B_c (kh)^2 (Eq. 8.1.10), to the thesis's 4 digits
    kh = baseline.k * baseline.h
    assert example_vehicle.B_b == pytest.approx(baseline.B_c * kh**2, rel=1e-3)


def test_derived_constants(baseline, riw_baseline):
    # THESIS_NOTES §1, quoted to 4 digits: tolerance 5e-4 relative (rounding of the last digit)
    assert baseline.kinematic_frequency(100 * MPH) == pytest.approx(6.226, rel=5e-4)
    assert baseline.carbody_lateral_frequency == pytest.approx(6.098, rel=5e-4)
    assert baseline.normalized_carbody_inertia == pytest.approx(0.903, rel=5e-4)
    assert baseline.carbody_yaw_frequency == pytest.approx(6.719, rel=5e-4)   # Eq. 9.1.10
    kh = baseline.k * baseline.h
    assert 4 * riw_baseline.K_L * kh**2 / (SLUG * INCH**2) == pytest.approx(3.717e8, rel=5e-4)
    assert 100 * MPH / (4 * kh) == pytest.approx(8.94, rel=5e-4)               # Eq. 4.3.3
    # K_L from Eq. A.3.1 with W = (m_b + m_c) g / 4 is within 0.1 % of Table 3-5
    W = (baseline.m_b + baseline.m_c) * 9.80665 / 4
    K_L = W / baseline.delta_R / math.cos(baseline.alpha) ** 3
    assert K_L == pytest.approx(riw_baseline.K_L, rel=1e-3)


def test_replace_and_frozen(baseline):
    other = baseline.replace(K_b=0.0)
    assert other.K_b == 0.0 and baseline.K_b > 0
    with pytest.raises(dataclasses.FrozenInstanceError, match="cannot assign to field 'K_b'"):
        baseline.K_b = 1.0
    with pytest.raises(ParameterError, match=r"unknown parameter\(s\) \['K_bb'\]; valid names are"):
        baseline.replace(K_bb=1.0)


RULES = [
    ("m_b", 0.0, "> 0"), ("m_c", -1.0, "> 0"), ("I_b", 0.0, "> 0"), ("I_c", -5.0, "> 0"),
    ("h", 0.0, "> 0"), ("k", -1.0, "> 0"), ("r_0", 0.0, "> 0"), ("L", 0.0, "> 0"),
    ("alpha", -0.01, ">= 0"), ("K_b", -1.0, ">= 0"), ("B_b", -1.0, ">= 0"),
    ("K_c", -1.0, ">= 0"), ("B_c", -1.0, ">= 0"), ("K_L", -1.0, ">= 0"), ("f", 0.0, "> 0"),
    ("delta_R", 0.0, "> 0"),
    ("m_b", float("nan"), "finite"), ("K_c", float("inf"), "finite"),
]


@pytest.mark.parametrize("name,value,rule", RULES)
def test_validation_names_field_value_and_rule(baseline, name, value, rule):
    with pytest.raises(ParameterError) as exc:
        baseline.replace(**{name: value})
    msg = str(exc.value)
    assert name in msg and rule in msg
    if math.isfinite(value):
        assert repr(value) in msg


def test_non_number_rejected(baseline):
    with pytest.raises(ParameterError, match=r"m_b: expected a real number in kg, got 'heavy'"):
        VehicleParams(**{**baseline.to_dict(), "m_b": "heavy"})


def test_thesis_vehicles_are_plausible():
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        plants.thesis_baseline(), plants.thesis_riw_baseline(), plants.thesis_example_vehicle()


# Table 3-5 in SI, typed here (1 slug·in²/s² = SLUG·INCH² N·m): the plausible range of a
# field is this value ÷/× 1000 (README, Errors and limits).
K_B_SI = 4.196e8 * SLUG * INCH**2
M_C_SI = 1300 * SLUG


@pytest.mark.parametrize("name,value,lo,hi,unit", [
    ("K_b", 1e300, K_B_SI / 1e3, K_B_SI * 1e3, "N*m"),
    ("K_b", K_B_SI * 1.01e3, K_B_SI / 1e3, K_B_SI * 1e3, "N*m"),
    ("m_c", M_C_SI / 1.01e3, M_C_SI / 1e3, M_C_SI * 1e3, "kg"),
    ("alpha", 30.0, 0.025e-3, 25.0, "dimensionless"),
])
def test_implausible_values_warn_with_the_range(baseline, name, value, lo, hi, unit):
    with pytest.warns(PlausibilityWarning) as rec:
        p = baseline.replace(**{name: value})
    assert getattr(p, name) == value                            # a warning, not an error
    msg = str(rec[0].message)
    assert msg.startswith(f"{name} = {value:.4g} {unit} is outside rail practice")
    assert f"({lo:.3g} … {hi:.3g} {unit}" in msg


@pytest.mark.parametrize("name,factor", [("K_b", 0.0), ("K_b", 999.0), ("K_b", 1 / 999), ("m_c", 500.0)])
def test_values_inside_the_range_or_zero_do_not_warn(baseline, name, factor):
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        baseline.replace(**{name: getattr(baseline, name) * factor})
