"""RMS tracking error, steady curving and control power against the thesis."""
import numpy as np
import pytest

import controllers
import plants
import workbench
from workbench.analysis.curving import closed_form_lmo
from conftest import FT, MPH


def test_rms_tracking_error_baseline_100mph(baseline):
    te = workbench.rms_tracking_error(dict(params=baseline), [100 * MPH])
    assert te.rms_inch[0] == pytest.approx(0.14, rel=0.05)         # §4.4
    assert te.rel_accuracy[0] < 1e-4


def test_rms_tracking_error_riw_range(riw_baseline):
    V = np.linspace(50, 300, 11) * MPH
    te = workbench.rms_tracking_error(dict(params=riw_baseline, truck="riw"), V)
    assert np.all((0.06 <= te.rms_inch) & (te.rms_inch <= 0.18))  # §5.4


def test_tracking_integral_independent_brute_force(baseline):
    """The analytic tail and low-end piece against a plain wide-band trapezoid to 2 kHz
    plus the delay-only tail estimate A·V/(2 ω_max)."""
    V = 100 * MPH
    te = workbench.rms_tracking_error(dict(params=baseline), [V])
    plant = plants.build(baseline, speed=V)
    w = np.logspace(-4, np.log10(2 * np.pi * 2000), 400000)
    G = plant.frequency_response(w, outputs="te")("te")
    A = 1.2566e-6 * FT
    ms = A * V * (np.trapezoid(np.abs(G) ** 2 / w**2, w) + 0.5 / w[-1])
    assert te.rms_m[0] == pytest.approx(np.sqrt(ms), rel=2e-4)


def test_unstable_speed_gives_no_number(baseline):
    """Above V_c (89.6 m/s) the RMS is unbounded: NaN and a status, not an exception
    (see tests/workbench/test_unstable_speeds.py for the rule across analyses)."""
    te = workbench.rms_tracking_error(dict(params=baseline), [95.0])
    assert np.isnan(te.rms_m[0]) and te.status[0].startswith("unstable (ζ = -")


def test_curving_rc_low_speed_limit(baseline):
    c = workbench.steady_curving(dict(params=baseline), [0.01])
    assert c.yR[""][0] == pytest.approx(baseline.r_0 * baseline.h / baseline.alpha, rel=1e-6)  # Eq. 10.2.21


@pytest.mark.parametrize("truck,gains", [("rc", None), ("riw", None), ("rc", "steer"), ("rc", "asym")])
def test_curving_closed_form_equals_equilibrium(baseline, riw_baseline, example_vehicle, truck, gains):
    p = riw_baseline if truck == "riw" else baseline
    g = None
    if gains == "steer":
        g = controllers.relative_steering(p, (1.5, 1.0, 0.0))
    elif gains == "asym":
        p, g = controllers.passive_asymmetric(example_vehicle, 0.25, 0.5)
    V = np.linspace(1.0, 90.0, 12)
    c = workbench.steady_curving(dict(params=p, truck=truck, gains=g), V)
    np.testing.assert_allclose(c.yR[""], c.closed_form["y_b_R_m2"], rtol=1e-9)
    np.testing.assert_allclose(c.phiR[""], c.closed_form["phi_b_R_m"], rtol=1e-9, atol=1e-12)


def test_riw_error_crosses_rc_near_110_ft_s(baseline, riw_baseline):
    V = np.linspace(50, 200, 3001) * FT
    rc = closed_form_lmo(baseline, V, "rc")[0]
    riw = closed_form_lmo(riw_baseline, V, "riw")[0]
    cross = V[np.argmax(riw > rc)]
    assert cross / FT == pytest.approx(110, rel=0.05)                # §10.4, Fig. 10-6


def test_steering_raises_curving_error_with_eps1(baseline):
    V = np.array([20.0, 40.0, 60.0])
    errs = [workbench.steady_curving(dict(params=baseline, eps=(e, 0, 0)), V).yR[""] for e in (0, 1, 2)]
    assert np.all(errs[1] > errs[0]) and np.all(errs[2] > errs[1])  # Fig. 10-8


def test_rpb_curving_without_yaw_stiffness_equals_lmo(baseline):
    """RPB steady curving (beyond the thesis).  With K_b = 0 the track's turn along the
    body (±L/R at the trucks) loads nothing, the chord offset L²/(2R) is taken up by y_c,
    and by symmetry each truck carries m_c V²/R: both trucks then curve exactly as the
    LMO truck.  With the baseline K_b the yaw preload ∓K_b L/R makes the leading truck
    err more than the LMO estimate (§10.7, 'vehicle length and second truck')."""
    V = np.array([5.0, 20.0, 40.0])
    p = baseline.replace(K_b=0.0)
    rpb = workbench.steady_curving(dict(params=p, carbody="rpb"), V)
    lmo = workbench.steady_curving(dict(params=p), V)
    for s in ("1", "2"):
        np.testing.assert_allclose(rpb.yR[s], lmo.yR[""], rtol=1e-9)
        np.testing.assert_allclose(rpb.phiR[s], lmo.phiR[""], rtol=1e-9, atol=1e-12)
    rpb = workbench.steady_curving(dict(params=baseline, carbody="rpb"), V)
    lmo = workbench.steady_curving(dict(params=baseline), V)
    assert np.all(rpb.yR["1"] > lmo.yR[""]) and np.all(rpb.yR["2"] < lmo.yR[""])


def test_control_power_steering_at_100mph_below_06hp(baseline):
    for eps in [(1, 0, 0), (1, 1, 0), (1, 1, 1)]:
        cp = workbench.control_power(dict(params=baseline, eps=eps), [100 * MPH])
        assert 0 < cp.hp[0] <= 0.6                                   # §7.5, Fig. 7-8
        assert cp.watts[0] == pytest.approx(cp.hp[0] * 745.6998715822702)


def test_control_power_zero_without_control(baseline):
    cp = workbench.control_power(dict(params=baseline), [100 * MPH])
    assert cp.watts[0] == 0.0


@pytest.mark.parametrize("eps,V", [((0.0, 1.0, 0.0), 30.0), ((1.0, 1.0, 1.0), 100 * MPH)])
def test_control_power_equals_independent_integral(baseline, eps, V):
    """Eq. 6.7.2 by an independent path: the plant's own outputs T_act (controller torque)
    and domega_rel (truck-carbody yaw rate), Re(H_T H_ω*)·AV/ω² integrated by a plain
    trapezoid on a dense uniform grid over 0.3–30 Hz (1e-4)."""
    cp = workbench.control_power(dict(params=baseline, eps=eps), [V])
    w = 2 * np.pi * np.linspace(0.3, 30, 300001)
    plant = plants.build(baseline, speed=V, gains=controllers.relative_steering(baseline, eps))
    fr = plant.frequency_response(w, outputs=["T_act", "domega_rel"])
    direct = np.trapezoid(np.real(fr("T_act") * np.conj(fr("domega_rel"))) * 1.2566e-6 * FT * V / w**2, w)
    assert cp.watts[0] == pytest.approx(direct, rel=1e-4)
