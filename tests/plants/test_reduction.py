"""Balanced truncation of the plant state space (``reduced_order=``, ``reduced_order_for``)
against the exact-delay response, the full Padé system and an independent Gramian path."""
import control as ct
import numpy as np
import pytest
import scipy.linalg as sla
import slycot

import plants
from plants import ModelError
from plants.numerics.reduction import STABILITY_MARGIN, balanced_realization, error_bound, truncate
from plants.statespace import exact_response, reduced_order_for, ss_response
from conftest import MPH

#: Rounding of the balanced realisation itself, relative to the largest gain: measured
#: 1e-10 (the full-order balanced system against the original); allowed 1e-9.
BALANCING_ROUNDING = 1e-9


def _grid(n, lo=0.1, hi=30.0):
    return 2 * np.pi * np.logspace(np.log10(lo), np.log10(hi), n)


def _resolved_grid(plant, n, lo=0.1, hi=30.0):
    """A log grid plus 41 points across each vehicle resonance in the band (ω = Im λ +
    |Re λ| tan θ): the LMO's hunting mode at 200 mph has ζ = 2.7e-4, far narrower
    than a log grid's spacing."""
    w = _grid(n, lo, hi)
    lam = plant.poles()
    lam = lam[(lam.imag > w[0]) & (lam.imag < w[-1])]
    pts = (lam.imag[:, None] + np.abs(lam.real)[:, None] * np.tan(np.linspace(-1.5, 1.5, 41))).ravel()
    return np.sort(np.concatenate([w, pts[(pts > w[0]) & (pts < w[-1])]]))


def _peak_error(H, exact):
    """max |H − exact| relative to each channel's peak |exact| on the grid."""
    return np.max(np.abs(H - exact) / np.abs(exact).max(axis=-1, keepdims=True))


def _cases():
    """RPB/LMO × RC/RIW × 50/100/200 mph at 1e-3 and 1e-5.  ``slow``: the RPB at 50 mph
    (170 states, ~5 s each) and the RIW and 50 mph cases at 1e-5."""
    for carbody in ("lmo", "rpb"):
        for truck in ("rc", "riw"):
            for mph in (50, 100, 200):
                for tol in (1e-3, 1e-5):
                    readme_case = truck == "rc" and mph in (100, 200)
                    slow = (carbody, mph) == ("rpb", 50) or (tol == 1e-5 and not readme_case)
                    yield pytest.param(carbody, truck, mph, tol, marks=[pytest.mark.slow] if slow else [])


@pytest.mark.parametrize("carbody,truck,mph,tol", list(_cases()))
def test_reduced_order_meets_its_error_and_bound(baseline, riw_baseline, carbody, truck, mph, tol):
    """The picked order's system is within ``tol`` of the exact-delay response
    (relative to each channel's peak) on an independent grid: 2–4 times denser than
    the helper's 600 points and resolving every vehicle resonance (measured never above
    the helper's own figure); its truncation error against the full Padé system stays
    below the a-priori 2·Σσ bound (plus BALANCING_ROUNDING); and one order less
    misses ``tol`` on the helper's grid."""
    plant = plants.build(baseline if truck == "rc" else riw_baseline, carbody, truck, speed=mph * MPH)
    r = reduced_order_for(plant, tol)
    sys = r.system
    outs = list(sys.output_labels)
    assert outs == [o for o in ("a_c", "a_c1", "a_c2") if o in plant.outputs]
    assert r.order == sys.nstates == sys.order and r.error <= tol and r.full_error <= tol
    w = _resolved_grid(plant, 1201 if r.order > 100 else 2401)
    H = ss_response(sys, w)
    assert _peak_error(H, exact_response(plant, w, outs, ["y_rf"])) <= tol
    full = plant.to_statespace(outputs=outs, inputs=["y_rf"])
    Hf = ss_response(full, w)
    assert np.abs(H - Hf).max() <= r.error_bound + BALANCING_ROUNDING * np.abs(Hf).max()
    bal = balanced_realization(full)
    if r.order > bal.n_unstable:
        H1 = ss_response(ct.ss(*truncate(bal, r.order - 1)), _grid(600))
        assert _peak_error(H1, exact_response(plant, _grid(600), outs, ["y_rf"])) > tol


def test_bound_holds_at_every_order_and_slices_are_truncations(baseline):
    """RPB at 200 mph (57 states, an unstable hunting pair kept exactly): for every kept
    order k, max over 0.01–300 Hz of |G_k − G| ≤ 2·Σ_{i>k} σ_i (Enns/Glover; measured
    ratio up to 0.99, so the bound is tight and a wrong σ would show); the leading-k
    slice of the balanced form equals slycot's own order-k truncation (1e-12)."""
    full = plants.build(baseline, "rpb", speed=200 * MPH).to_statespace(
        outputs=["a_c1", "a_c2"], inputs=["y_rf"])
    bal = balanced_realization(full)
    assert bal.n_unstable == 2
    w = _grid(400, 0.01, 300.0)
    Hf = ss_response(full, w)
    slack = BALANCING_ROUNDING * np.abs(Hf).max()
    for k in range(bal.n_unstable, bal.A.shape[0] + 1, 3):
        Hk = ss_response(ct.ss(*truncate(bal, k)), w)
        assert np.abs(Hk - Hf).max() <= error_bound(bal.hsv, bal.n_unstable, k) + slack, k
    n = full.nstates
    for k in (10, 30):
        nr, Ar, Br, Cr, _, _ = slycot.ab09md("C", "B", "S", n, 1, 2, full.A.copy(), full.B.copy(),
                                             full.C.copy(), alpha=-STABILITY_MARGIN, nr=k)
        Hd = ss_response(ct.ss(Ar[:nr, :nr], Br[:nr], Cr[:, :nr], full.D), w)
        Hk = ss_response(ct.ss(*truncate(bal, k)), w)
        assert np.abs(Hd - Hk).max() < 1e-10 * np.abs(Hf).max()


def test_hankel_singular_values_match_gramians(baseline):
    """On a small, well-conditioned system (LMO, 200 mph, 14 states) the Hankel singular
    values equal sqrt(eig(Wc·Wo)) from scipy's Lyapunov solver (measured 2e-11 of σ₁)."""
    sys = plants.build(baseline, "lmo", speed=200 * MPH).to_statespace(outputs=["a_c"], inputs=["y_rf"])
    Wc = sla.solve_continuous_lyapunov(sys.A, -sys.B @ sys.B.T)
    Wo = sla.solve_continuous_lyapunov(sys.A.T, -sys.C.T @ sys.C)
    ref = np.sort(np.sqrt(np.abs(np.linalg.eigvals(Wc @ Wo))))[::-1]
    hsv = plants.build(baseline, "lmo", speed=200 * MPH).to_statespace(
        outputs=["a_c"], inputs=["y_rf"], reduced_order=4).hankel_singular_values
    assert len(hsv) == sys.nstates
    np.testing.assert_allclose(hsv, ref, rtol=0, atol=1e-9 * ref[0])


@pytest.mark.parametrize("case", ["riw_no_gravitational_stiffness", "rail_velocity_input"])
def test_marginal_poles_are_kept_exactly(baseline, riw_baseline, case):
    """A pole at 0 is not truncated: the RPB on RIW trucks with K_L = 0 has a double
    pole at 0 (computed ±3e-7j), the ``v_rf`` input adds an integrator.  They stay in
    the reduced system (|λ| < 1e-6), which still meets 1e-3 of the peak against the
    exact delays (v_rf: G_y/(jω)); asking for fewer states than they need is an error."""
    if case == "riw_no_gravitational_stiffness":
        plant = plants.build(riw_baseline.replace(K_L=0.0), "rpb", "riw", speed=100 * MPH)
        rail_input, n_marginal = "y_rf", 2
    else:
        plant = plants.build(baseline, "lmo", speed=100 * MPH)
        rail_input, n_marginal = "v_rf", 1
    r = reduced_order_for(plant, 1e-3, rail_input=rail_input)
    sys = r.system
    assert sys.n_unstable == n_marginal and sys.state_labels[:n_marginal] == [
        f"xu{k + 1}" for k in range(n_marginal)]
    kept = np.linalg.eigvals(sys.A[:n_marginal, :n_marginal])
    assert np.all(np.abs(kept) < 1e-6)
    w = _resolved_grid(plant, 1200)
    exact = exact_response(plant, w, list(sys.output_labels), [rail_input])
    assert _peak_error(ss_response(sys, w), exact) <= 1e-3
    with pytest.raises(ModelError, match=rf"reduced_order = {n_marginal - 1}: .* {n_marginal} poles"):
        plant.to_statespace(rail_input=rail_input, reduced_order=n_marginal - 1)


def test_reduced_statespace_interface(baseline):
    plant = plants.build(baseline, "rpb", speed=200 * MPH)
    full_r = plant.realize()
    red_r = plant.realize(reduced_order=40)
    full, red = full_r.system, red_r.system
    assert red.input_labels == full.input_labels and red.output_labels == full.output_labels
    assert red.nstates == red.order == 40 and red.full_order == full.nstates
    assert red_r.vehicle_states == 0 and red_r.pade_orders == full_r.pade_orders
    assert red_r.dropped_outputs == full_r.dropped_outputs
    assert red_r.order == red.order and red_r.full_order == red.full_order
    assert red_r.error_bound == red.error_bound and red_r.hankel_singular_values is red.hankel_singular_values
    assert red.state_labels[:2] == ["xu1", "xu2"] and red.state_labels[2] == "xb1"
    hsv = red.hankel_singular_values
    assert np.all(np.diff(hsv) <= 0) and red.error_bound == pytest.approx(2 * hsv[38:].sum())
    for bad in (-1, 2.5, "10"):
        with pytest.raises(ModelError, match="reduced_order"):
            plant.to_statespace(reduced_order=bad)
    with pytest.raises(ModelError, match="tol"):
        reduced_order_for(plant, 0.0)
    with pytest.raises(ModelError, match="band_hz"):
        reduced_order_for(plant, 1e-3, band_hz=(10.0, 1.0))
    with pytest.raises(ModelError, match="already errs"):
        reduced_order_for(plant, 1e-12)
    d = reduced_order_for(plant, 1e-3).to_dict()
    assert d["order"] <= d["full_order"] and d["outputs"] == ["a_c", "a_c1", "a_c2"]
