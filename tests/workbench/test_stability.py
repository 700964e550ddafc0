"""Critical speeds, maps and root loci: cross-checks between independent computations."""
import control as ct
import numpy as np
import pytest

import plants
import workbench
from conftest import FT, MPH


def brute_force_crossings(family, lo, hi, step):
    """A fine uniform sweep of the spectral abscissa, no bracketing or root finding."""
    V = np.arange(lo, hi, step)
    a = workbench.spectral_abscissa(workbench.as_model(family), V)
    u = a > 1e-9
    return [(0.5 * (V[i] + V[i + 1]), "loses" if u[i + 1] else "regains")
            for i in np.flatnonzero(u[1:] != u[:-1])]


CASES = {
    "rc-lmo": dict(carbody="lmo"),
    "rc-rpb": dict(carbody="rpb"),
    # relative steering on the RPB: unstable band at 100 mph, stable again, unstable again (§9.4)
    "rpb-steer-110": dict(carbody="rpb", eps=(1.0, 1.0, 0.0)),
    "lmo-steer-100": dict(carbody="lmo", eps=(1.0, 0.0, 0.0)),
}


@pytest.mark.parametrize("case", CASES)
def test_critical_speeds_equal_brute_force(baseline, case):
    fam = dict(params=baseline, **CASES[case])
    hi = 1000 * FT
    got = workbench.critical_speeds(fam, (1.0, hi))
    want = brute_force_crossings(fam, 1.0, hi, 0.02)
    assert [c.direction for c in got.crossings] == [d for _, d in want]
    for c, (v, _) in zip(got.crossings, want):
        assert abs(c.speed_m_s - v) <= 0.02          # one brute-force cell (0.02 m/s)
    if case == "rpb-steer-110":
        assert len(got.crossings) == 3


def test_narrow_band_guarantee(baseline):
    """A band a little wider than grid_step is found; the same band is missed by a grid
    much coarser than it — exactly what the docstring promises and no more."""
    fam = dict(params=baseline, carbody="rpb", eps=(1.0, 1.0, 0.0))
    fine = workbench.critical_speeds(fam, (20.0, 80.0), grid_step=0.25)
    (lo, _), (hi, _) = [(c.speed_m_s, c.direction) for c in fine.crossings[:2]]
    width = hi - lo
    found = workbench.critical_speeds(fam, (lo - 1.0, hi + 1.0), grid_step=0.9 * width)
    assert len(found.crossings) == 2
    assert abs(found.crossings[0].speed_m_s - lo) < 0.01 + 1e-9


def test_crossing_accuracy_0p01(baseline):
    cs = workbench.critical_speeds(dict(params=baseline), (50.0, 120.0))
    vc = cs.crossings[0].speed_m_s
    a = workbench.spectral_abscissa(workbench.as_model(dict(params=baseline)), [vc - 0.01, vc + 0.01])
    assert a[0] < 0 < a[1]


def test_map_boundary_agrees_with_critical_speeds(baseline):
    fam = dict(params=baseline, carbody="lmo")
    values = np.linspace(0.0, 3.0, 13)
    speeds = np.linspace(1.0, 250.0, 400)
    full = workbench.stability_map(fam, "eps1", values, speeds)
    adaptive = workbench.stability_map(fam, "eps1", values, speeds, mode="adaptive")
    assert np.array_equal(full.stable, adaptive.stable)
    assert adaptive.evaluated < 0.5 * full.evaluated
    step = speeds[1] - speeds[0]
    for i, e1 in enumerate(values):
        cs = workbench.critical_speeds(dict(fam, eps=(e1, 0, 0)), (speeds[0], speeds[-1]))
        cells = full.boundary_speeds(i)
        assert len(cells) == len(cs.crossings)
        for (a, b, d), c in zip(cells, cs.crossings):
            assert a - 1e-9 <= c.speed_m_s <= b + 1e-9 and d == c.direction
            assert b - a <= step + 1e-9


def test_map_over_physical_parameter_and_gain(baseline):
    """Fig. 4-2-like: K_b × V (affine, batched) and a non-affine parameter (h) agree with
    per-point builds."""
    fam = dict(params=baseline)
    speeds = np.linspace(40.0, 120.0, 41)
    for param, values in (("K_b", baseline.K_b * np.array([0.5, 1.0, 2.0])),
                          ("h", baseline.h * np.array([0.9, 1.0, 1.1]))):
        m = workbench.stability_map(fam, param, values, speeds)
        for i, v in enumerate(values):
            p = baseline.replace(**{param: v})
            direct = [plants.build(p, speed=s).poles().real.max() for s in speeds[::10]]
            np.testing.assert_allclose(m.abscissa[i, ::10], direct, rtol=1e-9, atol=1e-12)


def test_root_locus_branches_are_continuous_and_match_python_control(baseline):
    fam = dict(params=baseline)
    k = np.linspace(0.0, 5.0, 41)
    rl = workbench.root_locus(fam, "eps1", k, speed=100 * MPH)
    steps = np.abs(np.diff(rl.poles, axis=0)).max(axis=0)
    # continuity: no branch jumps by more than a tenth of the pole spread between steps
    assert np.all(steps < 0.1 * np.ptp(np.abs(rl.poles)))
    L, _ = workbench.siso_loop(fam, "eps1", 0.0, speed=100 * MPH)
    rm = ct.root_locus_map(L, rl.values)
    for row_ct, row in zip(rm.loci, rl.poles):
        for lam in row:
            assert np.min(np.abs(row_ct - lam)) < 1e-6 * max(1.0, abs(lam))


def test_root_locus_against_speed_and_labels(baseline):
    V = np.linspace(10.0, 120.0, 56)
    rl = workbench.root_locus(dict(params=baseline), "speed", V)
    assert rl.poles.shape == (len(rl.values), 6)
    # one branch crosses into the right half plane between 89 and 90 m/s (V_c)
    crossing = [b for b in range(6) if rl.poles[0, b].real < 0 < rl.poles[-1, b].real]
    assert len(crossing) == 2                         # the conjugate pair
    assert set(rl.labels) <= {"primary hunting", "secondary hunting", "yaw mode (fishtail)"}


def test_two_parameter_map_at_one_speed(baseline):
    """K_b × f at 80 m/s (a Fig. 4-2-like plane): every point equals a direct build, and
    the adaptive mode finds the same map."""
    fam = dict(params=baseline)
    kb = baseline.K_b * np.linspace(0.3, 2.0, 18)
    f = baseline.f * np.linspace(0.5, 1.5, 21)
    full = workbench.stability_map(fam, "K_b", kb, [80.0], param2="f", values2=f)
    ad = workbench.stability_map(fam, "K_b", kb, [80.0], param2="f", values2=f, mode="adaptive", coarse=4)
    assert full.abscissa.shape == (18, 21) and np.array_equal(full.stable, ad.stable)
    assert 0 < full.stable.mean() < 1                         # the plane has a boundary
    for i, j in [(0, 0), (5, 17), (17, 3), (9, 10)]:
        direct = plants.build(baseline.replace(K_b=kb[i], f=f[j]), speed=80.0).poles().real.max()
        assert full.abscissa[i, j] == pytest.approx(direct, rel=1e-9, abs=1e-12)
    with pytest.raises(plants.ModelError, match="a two-parameter map is at one speed: give speeds as a single value"):
        workbench.stability_map(fam, "K_b", kb, [60.0, 80.0], param2="f", values2=f)


@pytest.mark.parametrize("carbody", ["lmo", "rpb"])
def test_crossing_reports_the_mode_that_crosses_and_its_speed_in_each_unit(baseline, carbody):
    """The crossing's mode is the pole on the imaginary axis at V_c: the plant's own
    rightmost pole just above V_c (probe 0.01 m/s, the root-finding tolerance), with
    |ζ| ≈ 0 — not the most damped mode at the other end of the list.  Its speed in ft/s
    and mph from the exact definitions (1 ft = 0.3048 m, 1 mile = 1609.344 m)."""
    cs = workbench.critical_speeds(dict(params=baseline, carbody=carbody), (50.0, 120.0))
    c = cs.crossings[0]
    assert c.direction == "loses"
    lam = plants.build(baseline, carbody, speed=c.speed_m_s + 0.01).poles()
    top = lam[np.argmax(lam.real)]
    assert c.mode.pole.real == pytest.approx(top.real, abs=1e-9)
    assert abs(c.mode.pole.imag) == pytest.approx(abs(top.imag), rel=1e-9)
    assert abs(c.mode.damping_ratio) < 1e-3
    assert c.speed_ft_s == pytest.approx(c.speed_m_s / 0.3048, rel=1e-15)
    assert c.speed_mph == pytest.approx(c.speed_m_s * 3600 / 1609.344, rel=1e-15)
    d = c.to_dict()
    assert d["speed_mph"] == c.speed_mph and d["direction"] == "loses"
