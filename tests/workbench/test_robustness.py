"""Monte Carlo over parameter spreads: batched eigenvalues against per-sample assembly,
reproducibility, and the physics of conicity and critical speed."""
import numpy as np
import pytest
from scipy.optimize import brentq

from controllers import gains_controller, relative_steering
from controllers.design import ScheduledController
from plants import ModelError
from plants.realization import system_matrix
from workbench import as_model, spectral_abscissa
from workbench.certificates.robustness import DEFAULT_SPREAD, robustness
from workbench.analysis.scorecard import damping_ratios

V_C = 89.5  # m/s, passive RC-LMO critical speed (293.7 ft/s)


def per_sample(family_of, result, indices):
    """max Re λ and min ζ of the given samples, each assembled with plants.assemble."""
    re, zeta = [], []
    for i in indices:
        lam = np.linalg.eigvals(system_matrix(as_model(family_of(result.sample(i))), result.speeds_m_s))
        re.append(lam.real.max(axis=-1))
        zeta.append(damping_ratios(lam).min(axis=-1))
    return np.array(re).T, np.array(zeta).T


def test_nominal_vehicle_stable_below_and_unstable_above_the_critical_speed(baseline):
    r = robustness(dict(params=baseline), speeds=[60.0, 110.0], spread={}, n_samples=50)
    np.testing.assert_array_equal(r.fraction_stable, [1.0, 0.0])
    nominal = spectral_abscissa(as_model(dict(params=baseline)), [60.0, 110.0])
    np.testing.assert_allclose([w["max_real_1_s"] for w in r.worst], nominal, rtol=0, atol=1e-12)


def test_batched_result_agrees_with_per_sample_assembly(baseline):
    r = robustness(dict(params=baseline), speeds=[60.0, 95.0], spread={"f": 0.5}, n_samples=200, seed=7)
    re, zeta = per_sample(lambda s: dict(params=baseline.replace(**s)), r, range(200))
    np.testing.assert_array_equal(re <= 1e-9, r.max_real_1_s <= 1e-9)       # same verdicts
    np.testing.assert_allclose(r.max_real_1_s, re, rtol=0, atol=1e-9)        # 1/s
    np.testing.assert_allclose(r.min_damping, zeta, rtol=0, atol=1e-9)
    assert 0.0 < r.fraction_stable[1] < 1.0                                  # a test with both verdicts


def test_all_default_parameters_with_frozen_steering_gains_and_bilinear_f_alpha(baseline):
    """RPB with ε = (1, 1, 0): the law's gains are hardware (frozen at the nominal f), the
    conicity and creep coefficient enter bilinearly; every default parameter is spread."""
    fam = dict(params=baseline, carbody="rpb", eps=(1.0, 1.0, 0.0))
    r = robustness(fam, speeds=[20.0, 60.0], n_samples=400, seed=1)
    assert set(r.spread) == set(DEFAULT_SPREAD)
    assert r.expansion_error < 1e-12
    gains = relative_steering(baseline, (1.0, 1.0, 0.0))
    idx = list(range(0, 400, 20))
    re, _ = per_sample(lambda s: dict(params=baseline.replace(**s), carbody="rpb", gains=gains), r, idx)
    np.testing.assert_allclose(r.max_real_1_s[:, idx], re, rtol=0, atol=1e-9)


def test_scheduled_controller_is_taken_at_each_speed(baseline):
    K1 = gains_controller(relative_steering(baseline, (1, 1, 0)), "lmo", name="k")
    K2 = gains_controller(relative_steering(baseline, (2, 0.5, 0)), "lmo", name="k")
    S = ScheduledController([(1 / 150, K1), (1 / 20, K2)])
    r = robustness(dict(params=baseline), S, speeds=[30.0, 120.0], spread={"f": 0.3, "alpha": (0.02, 0.1)},
                   n_samples=60, seed=2)
    for j, V in enumerate(r.speeds_m_s):
        for i in (0, 17, 59):
            m = as_model(dict(params=baseline.replace(**r.sample(i)), controller=S(V)))
            assert abs(np.linalg.eigvals(system_matrix(m, V)).real.max() - r.max_real_1_s[j, i]) < 1e-9


def test_same_seed_same_result_and_chunking_does_not_matter(baseline):
    kw = dict(speeds=[80.0, 100.0], spread={"f": 0.5, "alpha": (0.01, 0.05), "m_b": 0.2}, n_samples=300)
    a = robustness(dict(params=baseline), seed=11, **kw)
    b = robustness(dict(params=baseline), seed=11, **kw)
    c = robustness(dict(params=baseline), seed=12, **kw)
    d = robustness(dict(params=baseline), seed=11, chunk=7, **kw)
    np.testing.assert_array_equal(a.max_real_1_s, b.max_real_1_s)
    np.testing.assert_array_equal(a.samples["f"], b.samples["f"])
    assert a.worst == b.worst
    assert not np.array_equal(a.samples["f"], c.samples["f"])
    np.testing.assert_array_equal(a.samples["alpha"], d.samples["alpha"])
    np.testing.assert_allclose(a.max_real_1_s, d.max_real_1_s, rtol=0, atol=1e-12)


def test_lower_conicity_raises_the_critical_speed(baseline):
    """At 100 m/s (above the nominal V_c) the RC truck is stable exactly for α below a
    critical conicity α_c(100 m/s) < 0.025, found by root finding on the nominal model;
    a spread moved to lower α raises the stable fraction."""
    V = 100.0
    a_c = brentq(lambda a: spectral_abscissa(as_model(dict(params=baseline.replace(alpha=a))), V)[0],
                 0.005, 0.025, xtol=1e-10)
    assert a_c < baseline.alpha
    low = robustness(dict(params=baseline), speeds=V, spread={"alpha": (0.01, 0.025)}, n_samples=2000)
    high = robustness(dict(params=baseline), speeds=V, spread={"alpha": (0.025, 0.04)}, n_samples=2000)
    assert high.fraction_stable[0] == 0.0 < low.fraction_stable[0]
    alpha = low.samples["alpha"]
    far = np.abs(alpha - a_c) > 1e-6
    np.testing.assert_array_equal((low.max_real_1_s[0] <= 1e-9)[far], (alpha < a_c)[far])
    # and, below V_c, every conicity in the low spread is stable
    assert robustness(dict(params=baseline), speeds=60.0, spread={"alpha": (0.01, 0.025)},
                      n_samples=200).fraction_stable[0] == 1.0


@pytest.mark.parametrize("spread, match", [
    ({"mass": 0.1}, r"unknown parameter\(s\) \['mass'\]; valid names are \['f', 'alpha'"),
    ({"m_b": 1.0}, "allows m_b = 0"),
    ({"m_b": (-10.0, 1e4)}, "allows m_b = -10"),
    ({"K_b": (-1.0, 1e6)}, "must stay ≥ 0"),
    ({"B_b": 0.2}, "relative to the nominal B_b = 0"),
    ({"f": -0.1}, "finite and ≥ 0"),
    ({"f": (2e7, 1e7)}, "lo ≤ hi"),
    ({"f": "lots"}, r"spread\['f'\]"),
])
def test_bad_spreads_are_refused(spread, match, baseline):
    with pytest.raises(ValueError, match=match):
        robustness(dict(params=baseline), speeds=50.0, spread=spread, n_samples=10)


def test_bad_arguments(baseline):
    fam = dict(params=baseline)
    with pytest.raises(ValueError, match=r"speeds\[1\] = -1.0: must be > 0"):
        robustness(fam, speeds=[50.0, -1.0], n_samples=10)
    with pytest.raises(ModelError, match="n_samples = 0"):
        robustness(fam, speeds=50.0, n_samples=0)
    with pytest.raises(ModelError, match="seed"):
        robustness(fam, speeds=50.0, n_samples=10, seed=1.5)


def test_units_and_result_is_data(baseline):
    r = robustness(dict(params=baseline), speeds="200 ft/s",
                   spread={"f": ("2e6 lbf", "3.5e6 lbf")}, n_samples=100)
    assert r.speeds_m_s[0] == pytest.approx(60.96)
    lbf = 4.4482216152605
    assert r.spread["f"] == pytest.approx((2e6 * lbf, 3.5e6 * lbf))
    assert np.all((r.samples["f"] >= 2e6 * lbf) & (r.samples["f"] <= 3.5e6 * lbf))
    d = r.to_dict()
    assert d["fraction_stable"] == r.fraction_stable.tolist() and "samples" not in d
    assert d["worst"][0]["params"]["f"] == r.samples["f"][d["worst"][0]["index"]]
    assert "% stable" in r.text()
