"""Equations of motion against the thesis's closed forms and limits."""
import re

import numpy as np
import pytest

import plants
from plants import ModelError
from plants.realization import system_matrix
from thesis_tables import table_3_3_denominator, table_3_4_denominator
from conftest import FT, MPH

SPEEDS = [5.0, 30 * MPH, 100 * MPH, 200 * MPH, 400 * FT]


def _charpoly(model, V):
    return np.poly(np.linalg.eigvals(system_matrix(model, V))).real


def _vehicles():
    base = plants.thesis_baseline()
    riw = plants.thesis_riw_baseline()
    return [
        ("rc", base),
        ("riw", riw),
        # RC truck on profiled wheels with yaw damping: exercises every term of the table
        ("rc", riw.replace(B_b=2e4, alpha=0.05)),
    ]


@pytest.mark.parametrize("V", SPEEDS)
@pytest.mark.parametrize("truck,params", _vehicles())
def test_lmo_parallel_polynomial_is_table_3_3(truck, params, V):
    # Table 3-3 typed independently in tests/thesis_tables.py; 1e-9 relative per coefficient
    got = _charpoly(plants.assemble(params, "lmo", truck), V)
    want = np.array(table_3_3_denominator(params, V, truck))
    np.testing.assert_allclose(got, want, rtol=1e-9)


@pytest.mark.parametrize("V", SPEEDS)
@pytest.mark.parametrize("truck,params", _vehicles())
@pytest.mark.parametrize("kb_over_bb", [1.0, 5.0])     # the two series dampers of Fig. 4-12
def test_lmo_series_polynomial_is_table_3_4(truck, params, V, kb_over_bb):
    p = params.replace(B_b=params.K_b / kb_over_bb)
    model = plants.assemble(p, "lmo", truck, "series")
    assert model.n_dof == 4 and len(plants.build(p, "lmo", truck, "series", speed=V).state_names) == 7
    np.testing.assert_allclose(_charpoly(model, V), table_3_4_denominator(p, V, truck), rtol=1e-9)


def test_rpb_matrices_match_figure_3_11(baseline):
    """Cross-check a few entries of the assembled RPB against Fig. 3-11 (Table 3-1 groups)."""
    p, V = baseline, 100 * MPH
    pl = plants.build(p, "rpb", speed=V)
    from plants.realization import first_order
    fo = first_order(pl.model, V)
    A = fo.A
    i = {n: k for k, n in enumerate(fo.state_names)}
    g1, g2, g4 = p.B_c / p.m_b, p.K_c / p.m_b, p.K_b / p.I_b
    g5, g7 = 4 * p.f / (p.m_b * V), 4 * p.f / p.m_b
    g8 = 4 * p.f * p.h * p.alpha / (p.I_b * p.r_0)
    g9 = 4 * p.f * p.h**2 * (p.k**2 + 1) / (p.I_b * V)
    rho_m, rho_i, q_l = p.m_b / p.m_c, p.I_b / p.I_c, p.m_b * p.L / p.I_c
    assert A[i["v_c"], i["y_c"]] == pytest.approx(-rho_m * g2)
    assert A[i["v_c"], i["y_b2"]] == pytest.approx(rho_m * g2 / 2)
    assert A[i["omega_c"], i["phi_c"]] == pytest.approx(-2 * rho_i * g4 - 2 * p.L * q_l * g2)
    assert A[i["omega_c"], i["y_b2"]] == pytest.approx(-q_l * g2)
    assert A[i["v_b1"], i["omega_c"]] == pytest.approx(p.L * g1)
    assert A[i["v_b2"], i["phi_c"]] == pytest.approx(-p.L * g2)
    assert A[i["v_b1"], i["v_b1"]] == pytest.approx(-g1 - g5)
    assert A[i["v_b1"], i["phi_b1"]] == pytest.approx(g7)
    assert A[i["omega_b2"], i["y_b2"]] == pytest.approx(-g8)
    assert A[i["omega_b1"], i["omega_b1"]] == pytest.approx(-p.B_b / p.I_b - g9)


@pytest.mark.filterwarnings("ignore::plants.PlausibilityWarning")     # L → ∞ on purpose
@pytest.mark.parametrize("truck", ["rc", "riw"])
def test_rpb_reduces_to_lmo_for_long_dumbbell_carbody(baseline, riw_baseline, truck):
    """L → ∞ with I_c = 2 m_c L² (Eqs. 3.3.4–3.3.5): RPB poles → LMO poles, each twice.

    What couples the two halves is the yaw torque seen at the attachment point,
    (T_b1 + T_b2)/(2 m_c L), so the double poles split by O(1/L): at L = 10 km the
    poles agree to 1e-4 of their modulus, and the error falls at least tenfold per
    decade of L (a hundredfold for RIW, whose truck yaw does not feed back laterally).
    """
    p = baseline if truck == "rc" else riw_baseline
    V = 100 * MPH

    def error(L):
        long = p.replace(L=L, I_c=2 * p.m_c * L**2)
        lmo = plants.build(long, "lmo", truck, speed=V).poles()
        rpb = plants.build(long, "rpb", truck, speed=V).poles()
        twice = np.concatenate([lmo, lmo])
        # match each RPB pole to its nearest LMO pole
        return max(np.min(np.abs(lam - twice)) / abs(lam) for lam in rpb)

    e3, e4 = error(1e3), error(1e4)
    assert e4 < 1e-4
    assert e4 / e3 < 0.2          # at least first-order convergence in 1/L


def test_riw_without_yaw_secondary_front_and_rear_alike(riw_baseline):
    """Fig. 9-6: RIW, K_b = B_b = 0.  With no yaw torque and a dumbbell carbody (Ī_c = 1)
    each attachment point is an independent LMO, so |a_c1| = |a_c2| exactly; at the
    baseline Ī_c = 0.903 the band RMS over 0.1–30 Hz still agrees within 2 % (the RC
    baseline, with yaw coupling, differs by 27 %)."""
    w = 2 * np.pi * np.logspace(-1, np.log10(30), 1500)
    p = riw_baseline.replace(K_b=0.0, B_b=0.0)
    dumbbell = plants.build(p.replace(I_c=2 * p.m_c * p.L**2), "rpb", "riw", speed=100 * MPH)
    fr = dumbbell.frequency_response(w, outputs=["a_c1", "a_c2"])
    np.testing.assert_allclose(abs(fr("a_c1")), abs(fr("a_c2")), rtol=1e-10)
    lmo = plants.build(p, "lmo", "riw", speed=100 * MPH).frequency_response(w, outputs="a_c")
    np.testing.assert_allclose(abs(fr("a_c1")), abs(lmo("a_c")), rtol=1e-10)

    def rms_ratio(params, truck):
        f = plants.build(params, "rpb", truck, speed=100 * MPH).frequency_response(
            w, outputs=["a_c1", "a_c2"])
        phi = 1 / w**2
        return np.sqrt(np.trapezoid(abs(f("a_c2"))**2 * phi, w) / np.trapezoid(abs(f("a_c1"))**2 * phi, w))

    assert rms_ratio(p, "riw") == pytest.approx(1.0, abs=0.02)
    assert rms_ratio(plants.thesis_baseline(), "rc") > 1.2


@pytest.mark.filterwarnings("ignore::plants.PlausibilityWarning")     # B_b ≫ practice on purpose
def test_rpb_series_supported_and_consistent(example_vehicle):
    """RPB with K-B-series yaw (beyond the thesis): with a stiff damper the series link
    acts as the spring alone, so poles approach those of K-B-parallel with B_b = 0."""
    V = 100 * MPH
    p = example_vehicle.replace(B_b=example_vehicle.K_b * 1e4)      # K_b/B_b = 1e-4 1/s
    series = plants.build(p, "rpb", yaw_secondary="series", speed=V)
    assert len(series.state_names) == 14
    par = plants.build(p.replace(B_b=0.0), "rpb", speed=V).poles()
    ser = series.poles()
    # two extra slow real poles near -K_b/B_b·(…) → 0; the rest match the parallel model
    fast = ser[np.abs(ser) > 1e-2]
    for lam in par:
        assert np.min(np.abs(fast - lam)) < 1e-3 * abs(lam)


def test_general_gains_change_m_c_k(baseline):
    """Eqs. 6.2.1–6.2.2 as u = U q: D5 (acceleration) enters M, D3 C, D1 K, exactly."""
    D1, D3, D5 = 1e6, 2e5, 3e3
    m0 = plants.assemble(baseline, "lmo")
    m = plants.assemble(baseline, "lmo", gains={"D1": D1, "D2": D1, "D3": D3, "D4": D3,
                                                "D5": D5, "D6": D5})
    i = {d: k for k, d in enumerate(m.dofs)}
    # T_bc = -D y_b + D y_c on the truck yaw row, moved to the left: +D y_b - D y_c
    for mat, mat0, D in ((m.K, m0.K, D1), (m.C0, m0.C0, D3), (m.M, m0.M, D5)):
        delta = mat - mat0
        assert delta[i["phi_b"], i["y_b"]] == pytest.approx(D)
        assert delta[i["phi_b"], i["y_c"]] == pytest.approx(-D)
        delta[i["phi_b"], [i["y_b"], i["y_c"]]] = 0
        assert not delta.any()


def test_singular_mass_matrix_is_a_clear_error(baseline):
    # F_bc = -D15 ÿ_cb with D15 = m_c cancels the carbody inertia: M row y_c → 0
    with pytest.raises(ModelError, match=r"M \(after acceleration-feedback gains .*D15.*\) is singular"
                                         r".*reduce the acceleration gains"):
        plants.assemble(baseline, "lmo", gains={"D15": baseline.m_c})


@pytest.mark.filterwarnings("ignore::plants.PlausibilityWarning")
@pytest.mark.parametrize("carbody", ["lmo", "rpb"])
@pytest.mark.parametrize("name,value,unit", [("m_c", 1e-20, "kg"), ("I_b", 1e-12, "kg*m**2")])
def test_singular_mass_matrix_from_a_tiny_inertia_blames_the_inertia(baseline, carbody, name, value, unit):
    """No controller at all: the cause is the parameter, and the message must say so
    (not blame acceleration gains that are not there)."""
    with pytest.raises(ModelError) as exc:
        plants.assemble(baseline.replace(**{name: value}), carbody)
    msg = str(exc.value)
    assert f"{name} = {value:.4g} {unit}" in msg and f"check {name} and its unit" in msg
    assert "acceleration" not in msg


@pytest.mark.parametrize("kwargs,match", [
    (dict(carbody="lmb"), r"carbody='lmb': expected one of \['lmo', 'rpb'\]"),
    (dict(truck="iw"), r"truck='iw': expected one of \['rc', 'riw'\]"),
    (dict(yaw_secondary="serial"), r"yaw_secondary='serial': expected one of"),
    (dict(gains={"D19": 1.0}), r"unknown gain name\(s\) \['D19'\]; valid names are D1…D18"),
    (dict(gains=[1.0] * 5), r"gains: expected 18 values D1…D18, got 5"),
    (dict(gains={"D1": float("nan")}), r"gains.D1 = nan: must be finite"),
    (dict(gains={"D1": "3 m"}), r"gains.D1: '3 m' has dimension \[length\]"),
    (dict(gains="D1"), r"gains: expected a mapping of D1…D18, got str"),
])
def test_bad_model_options(baseline, kwargs, match):
    with pytest.raises(ModelError, match=match):
        plants.build(baseline, speed=10.0, **kwargs)


def test_gain_values_with_units(baseline):
    """Gains may carry their unit: D1 in N (torque per lateral displacement), D3 in N·s."""
    a = plants.assemble(baseline, gains={"D1": "1 kN", "D3": "2e3 N*s"})
    b = plants.assemble(baseline, gains={"D1": 1000.0, "D3": 2000.0})
    np.testing.assert_array_equal(a.K, b.K)
    np.testing.assert_array_equal(a.C0, b.C0)


def test_series_needs_a_damper(baseline):
    with pytest.raises(ModelError, match=r"yaw_secondary='series' needs B_b > 0 \(got B_b = 0.0 N\*m\*s\)"):
        plants.build(baseline, yaw_secondary="series", speed=10.0)


@pytest.mark.parametrize("speed,match", [
    (0.0, "speed = 0.0: must be > 0 m/s"), (-3.0, "speed = -3.0: must be > 0 m/s"),
    (float("nan"), "speed = nan: must be finite"), ("-5 mph", "speed = '-5 mph': must be > 0 m/s"),
    ("3 kg", "speed: '3 kg' has dimension [mass]"),
])
def test_speed_must_be_positive(baseline, speed, match):
    with pytest.raises(plants.ParameterError, match=re.escape(match)):
        plants.build(baseline, speed=speed)


def test_speed_quantity(baseline):
    a = plants.build(baseline, speed="100 mph").poles()
    b = plants.build(baseline, speed=100 * MPH).poles()
    np.testing.assert_allclose(a, b, rtol=1e-13)
