"""VehicleParams: presets in thesis units, derived constants, validation messages."""
import math

import pytest

from plants import ParameterError, VehicleParams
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
    with pytest.raises(Exception):
        baseline.K_b = 1.0
    with pytest.raises(ParameterError, match="K_bb"):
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
    with pytest.raises(ParameterError, match="m_b"):
        VehicleParams(**{**baseline.to_dict(), "m_b": "heavy"})
