"""Thesis controllers: gains, python-control closure, margins, and the replication claims
(THESIS_NOTES §3, items 8–13, 17)."""

import numpy as np
import pytest

import controllers
import plants
import workbench
from plants.realization import system_matrix
from conftest import FT, MPH


# -- gains ----------------------------------------------------------------------------
def test_relative_steering_scaling_by_hand(baseline):
    p = baseline
    g = controllers.relative_steering(p, (1.0, 2.0, 3.0))
    s = 4 * p.f * p.h * p.alpha / p.r_0                          # Eq. 7.1.4, N
    assert g["D1"] == g["D2"] == pytest.approx(s)
    assert g["D3"] == g["D4"] == pytest.approx(2.0 * s * 0.1)   # Eq. 7.1.5, N·s
    assert g["D5"] == g["D6"] == pytest.approx(3.0 * s * 0.01)  # Eq. 7.1.6, N·s²
    assert all(g[f"D{i}"] == 0 for i in range(7, 19))
    r = repr(g)
    assert "relative steering" in r and "D1=" in r and "N*s" in r and "D7" not in r


def test_passive_asymmetric_by_hand(example_vehicle):
    p = example_vehicle
    kh = p.k * p.h
    new, g = controllers.passive_asymmetric(p, 0.25, 0.5)
    K0, B0 = p.K_c / 1.25, p.B_c / 1.5                           # K_c, B_c kept (§8.1)
    assert new.K_c == pytest.approx(p.K_c) and new.B_c == pytest.approx(p.B_c)
    assert new.K_b == pytest.approx(p.K_b)                       # via K_b0 = K_b - K_c kh²
    assert new.B_b == pytest.approx(B0 * kh**2 * 1.5)            # = B_c (kh)² = example B_b
    assert new.B_b == pytest.approx(p.B_b, rel=1e-3)
    for n in ("D1", "D2", "D7", "D8"):
        assert g[n] == pytest.approx(K0 * kh * 0.75)
    for n in ("D3", "D4", "D9", "D10"):
        assert g[n] == pytest.approx(B0 * kh * 0.5)
    # symmetric κ = (1, 1) is the conventional suspension: no gains
    _, g1 = controllers.passive_asymmetric(p, 1.0, 1.0)
    assert not g1.nonzero()


def test_passive_asymmetric_errors(example_vehicle):
    with pytest.raises(plants.ModelError, match=r"sigma_k = -0.1: must be >= 0"):
        controllers.passive_asymmetric(example_vehicle, -0.1, 0.5)
    with pytest.raises(plants.ModelError, match=r"sigma_b = -1.0: must be >= 0"):
        controllers.passive_asymmetric(example_vehicle, 0.5, -1.0)
    with pytest.raises(plants.ModelError, match=r"sigma_k = True: expected a finite number"):
        controllers.passive_asymmetric(example_vehicle, True, 0.5)
    with pytest.raises(plants.ParameterError, match=r"l_k: cannot read 'abc' as a quantity"):
        controllers.passive_asymmetric(example_vehicle, 0.5, 0.5, l_k="abc")
    with pytest.raises(plants.ModelError, match=r"passive_asymmetric: params: expected plants.VehicleParams"):
        controllers.passive_asymmetric({"K_c": 1.0}, 0.5, 0.5)
    with pytest.warns(UserWarning, match=r"l_k = 2 m exceeds the truck half-wheelbase"):
        controllers.passive_asymmetric(example_vehicle, 0.5, 0.5, l_k=2.0, K_b0=0.0)


def test_passive_asymmetric_lever_arms_with_units(example_vehicle):
    """l_k = 40 in is 1.016 m: the same gains as the number in m (D1 = K_0 l_k (1 − σ_k))."""
    a = controllers.passive_asymmetric(example_vehicle, 0.25, 0.5, l_k="40 inch", l_b="1 m")[1]
    b = controllers.passive_asymmetric(example_vehicle, 0.25, 0.5, l_k=1.016, l_b=1.0)[1]
    assert a == b and a["D1"] == pytest.approx(example_vehicle.K_c / 1.25 * 1.016 * 0.75, rel=1e-12)


@pytest.mark.parametrize("eps,match", [
    ("110", r"eps = '110': expected three numbers \(ε1, ε2, ε3\)"),
    ((1.0, 1.0), r"eps = \(1.0, 1.0\): expected three numbers"),
    ((1.0, True, 0.0), r"eps\[1\] = True: expected a finite number \(ε2\)"),
    ((1.0, float("nan"), 0.0), r"eps\[1\] = nan: expected a finite number \(ε2\)"),
    (("1", 0, 0), r"eps\[0\] = '1': expected a finite number \(ε1\)"),
])
def test_relative_steering_refuses_what_is_not_three_numbers(baseline, eps, match):
    with pytest.raises(plants.ModelError, match=match):
        controllers.relative_steering(baseline, eps)


def test_relative_steering_needs_vehicle_params(baseline):
    with pytest.raises(plants.ModelError, match=r"relative_steering: params: expected plants.VehicleParams.*got dict"):
        controllers.relative_steering(baseline.to_dict(), (1, 0, 0))


def test_general_gains_mapping(baseline):
    g = controllers.GeneralGains(D1=1.0, D18=2.0)
    assert len(g) == 18 and g["D18"] == 2.0 and g.nonzero() == {"D1": 1.0, "D18": 2.0}
    with pytest.raises(plants.ModelError, match=r"unknown gain name\(s\) \['D19'\]"):
        controllers.GeneralGains(D19=1.0)
    plant = plants.build(baseline, speed=40.0, gains=g)        # accepted by the builder
    assert plant.config["gains"] == {"D1": 1.0, "D18": 2.0}
    # values with units (D1 in N, D15 in kg) and a plain list of 18
    u = controllers.GeneralGains({"D1": "2 kN", "D15": "3 lb"})
    assert u["D1"] == 2000.0 and u["D15"] == pytest.approx(3 * 0.45359237, rel=1e-12)
    assert controllers.GeneralGains([0.0] * 6 + [5.0] + [0.0] * 11)["D7"] == 5.0
    with pytest.raises(plants.ModelError, match=r"gains: expected 18 values D1…D18, got 3"):
        controllers.GeneralGains([1, 2, 3])
    with pytest.raises(plants.ModelError, match=r"gains.D1: cannot read 'abc' as a quantity"):
        controllers.GeneralGains({"D1": "abc"})


# -- python-control closure -------------------------------------------------------------
@pytest.mark.parametrize("carbody", ["lmo", "rpb"])
@pytest.mark.parametrize("eps", [(1, 0, 0), (1, 1, 1)])
def test_interconnected_poles_equal_direct_mck(baseline, carbody, eps):
    V = 100 * MPH
    K = controllers.relative_steering_controller(baseline, eps, carbody)
    cl = controllers.close_loop(plants.build(baseline, carbody, speed=V), K)
    ev = cl.poles()
    direct = plants.build(baseline, carbody, speed=V,
                          gains=controllers.relative_steering(baseline, eps)).poles()
    for lam in direct:
        assert np.min(np.abs(ev - lam)) < 1e-9 * abs(lam)


# -- Eq. 7.3.1 ---------------------------------------------------------------------------
@pytest.mark.parametrize("V", [20.0, 100 * MPH, 80.0])
def test_steering_changes_only_c2_c3_c4(baseline, V):
    p = baseline
    eps = (1.3, 0.7, 2.1)
    g = controllers.relative_steering(p, eps)
    m0, m1 = plants.assemble(p), plants.assemble(p, gains=g)
    c0 = np.poly(np.linalg.eigvals(system_matrix(m0, V))).real
    c1 = np.poly(np.linalg.eigvals(system_matrix(m1, V))).real
    k = 4 * p.f / (p.m_b * p.I_b)
    want = c0.copy()
    want[4] += g["D1"] * k          # c2 (index from s^6 down)
    want[3] += g["D3"] * k          # c3
    want[2] += g["D5"] * k          # c4
    np.testing.assert_allclose(c1, want, rtol=1e-9)
    # the acceleration numerator is unchanged: G_a·den is the same with and without control
    w = np.array([0.7, 3.0, 11.0, 40.0])
    Ga0 = plants.Plant(m0, V).frequency_response(w, outputs="a_c")("a_c")
    Ga1 = plants.Plant(m1, V).frequency_response(w, outputs="a_c")("a_c")
    s = 1j * w
    np.testing.assert_allclose(Ga1 * np.polyval(c1, s), Ga0 * np.polyval(c0, s), rtol=1e-8)


# -- stability claims ----------------------------------------------------------------------
def _crossings(fam, hi_ft=1000.0, step=0.25):
    return workbench.critical_speeds(fam, (0.3, hi_ft * FT), grid_step=step)


def test_lmo_steering_claims(baseline):
    cs = _crossings(dict(params=baseline, eps=(1, 1, 0)))
    assert cs.first_loss / FT == pytest.approx(600, rel=0.10)          # §7.2 chart, ±10 %
    cs = _crossings(dict(params=baseline, eps=(1, 1, 1)), hi_ft=3000.0, step=1.0)
    assert cs.stable_at_start and not cs.crossings                     # no V_c to 3000 ft/s
    v100 = _crossings(dict(params=baseline, eps=(1, 0, 0))).first_loss
    v0 = _crossings(dict(params=baseline)).first_loss
    assert v100 < v0                                                   # below 294 ft/s


def test_rpb_steering_claims(baseline):
    """§9.4: ε = (1,1,0) and (1,1,1) are unstable at 100 mph and stable again above
    ≈250 ft/s (we find the band edges below); ε = (1,0,0) is stable at 100 mph with a
    lower rear ASD hunting peak than the uncontrolled vehicle (Fig. 9-11)."""
    edges = {}
    for eps in [(1, 1, 0), (1, 1, 1)]:
        cs = _crossings(dict(params=baseline, carbody="rpb", eps=eps), hi_ft=600.0, step=0.1)
        c = cs.crossings
        assert c[0].direction == "loses" and c[1].direction == "regains"
        assert c[0].speed_m_s < 100 * MPH < c[1].speed_m_s
        assert 200 * FT < c[1].speed_m_s < 300 * FT                   # "≈ 250 ft/s"
        edges[eps] = (c[0].speed_ft_s, c[1].speed_ft_s)
    print("RPB steering unstable bands (ft/s):", edges)
    fam = dict(params=baseline, carbody="rpb", eps=(1, 0, 0))
    assert workbench.spectral_abscissa(workbench.as_model(fam), [100 * MPH])[0] < 0
    f = np.logspace(-1, 1, 3000)
    ctl = workbench.acceleration_psd(fam, f, [100 * MPH], location="a_c2").peak((0.3, 5))[1]
    unc = workbench.acceleration_psd(dict(params=baseline, carbody="rpb"), f, [100 * MPH],
                                     location="a_c2").peak((0.3, 5))[1]
    assert ctl[0] < 0.1 * unc[0]


def test_asymmetric_claims(example_vehicle):
    pa, ga = controllers.passive_asymmetric(example_vehicle, 0.25, 0.5)
    cs = workbench.critical_speeds(dict(params=pa, gains=ga), (0.3, 300 * MPH))
    assert cs.stable_at_start and not cs.crossings                     # §8.3: 0–300 mph
    # Fig. 9-12: with σ_b = 0 the RPB has an extra unstable band around 150 ft/s
    # (σ_k near 1) which the LMO does not show
    pa, ga = controllers.passive_asymmetric(example_vehicle, 1.0, 0.0)
    rpb = workbench.critical_speeds(dict(params=pa, gains=ga, carbody="rpb"), (0.3, 400 * FT))
    lo, hi = rpb.crossings[0].speed_ft_s, rpb.crossings[1].speed_ft_s
    assert rpb.crossings[0].direction == "loses" and lo < 150 < hi
    lmo = workbench.critical_speeds(dict(params=pa, gains=ga), (0.3, 400 * FT))
    assert not lmo.crossings


def test_asymmetry_raises_curving_error_iff_d1_below_threshold(baseline):
    """§10.6 from Eq. 10.2.18: with D1 = D7 the error rises iff D1 < 4f/(1+ρ_m)."""
    p = baseline
    thr = 4 * p.f / (1 + p.m_b / p.m_c)
    V = np.array([20.0, 50.0])
    y0 = workbench.steady_curving(dict(params=p), V).yR[""]
    for factor, rises in ((0.5, True), (1.5, False)):
        D = factor * thr
        y = workbench.steady_curving(dict(params=p, gains={"D1": D, "D2": D, "D7": D, "D8": D}), V).yR[""]
        assert np.all((y > y0) == rises)


def test_claim_17_example_vehicle(baseline, example_vehicle):
    """The thesis: example vehicle V_c = 292 ft/s vs baseline 294 (B_b lowers V_c).  Our
    model gives the example vehicle within 5 % of 292 ft/s but *above* the baseline — the
    discrepancy is recorded in reports/thesis_replication/replication.md."""
    ve = _crossings(dict(params=example_vehicle)).first_loss / FT
    vb = _crossings(dict(params=baseline)).first_loss / FT
    print(f"example vehicle {ve:.1f} ft/s, baseline {vb:.1f} ft/s")
    assert ve == pytest.approx(292, rel=0.05)
    assert vb == pytest.approx(294, rel=0.02)


# -- margins -----------------------------------------------------------------------------------
@pytest.mark.parametrize("V", [30 * MPH, 100 * MPH, 200 * MPH, 110.0])
@pytest.mark.parametrize("carbody,act", [("lmo", "T_bc"), ("rpb", "T_bc1")])
def test_nyquist_count_matches_closed_loop(baseline, V, carbody, act):
    m = workbench.loop_margins(dict(params=baseline, carbody=carbody, eps=(1, 1, 0)), V, act)
    assert m.nyquist_consistent


def test_gain_margins_are_where_stability_flips(baseline):
    """Above the passive critical speed the open loop is unstable (P = 2) and there are a
    lower and an upper gain margin; scaling the steering gains by them ±1 % flips stability."""
    fam = dict(params=baseline, eps=(1, 1, 0))
    m = workbench.loop_margins(fam, 110.0, "T_bc")
    assert m.open_loop_rhp == 2 and m.closed_loop_rhp == 0
    model = lambda g: workbench.as_model(dict(params=baseline, eps=(g, g, 0)))
    for gm, below_stable in ((m.gain_margin_lower, False), (m.gain_margin_upper, True)):
        a_lo = workbench.spectral_abscissa(model(0.99 * gm), [110.0])[0]
        a_hi = workbench.spectral_abscissa(model(1.01 * gm), [110.0])[0]
        assert (a_lo < 0) == below_stable and (a_hi < 0) == (not below_stable)
    assert 0 < m.delay_margin_s and 0 < m.disk_alpha < 2


def test_steering_controller_carbody_is_checked(baseline):
    """'LMO' (any case) gives the one-truck controller; anything else is refused by name."""
    import controllers
    K = controllers.relative_steering_controller(baseline, (1, 0, 0), carbody="LMO")
    assert list(K.output_labels) == ["T_bc"] and list(K.input_labels) == ["dy_rel", "dv_rel", "da_rel"]
    with pytest.raises(ValueError, match=r"carbody = 'bogie': expected 'lmo' or 'rpb'"):
        controllers.relative_steering_controller(baseline, (1, 0, 0), carbody="bogie")
