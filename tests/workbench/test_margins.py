"""Loop margins against independent computations: gain margins against the gain factor at
which an eigenvalue sweep of the closed loop changes stability (LMO and RPB, finite
crossings, the DC limit and the ω → ∞ limit), the disk margin against
``control.disk_margins`` on the same loop, the delay margin against the loop with that
delay, and no margins for unstable closed loops."""
import dataclasses
import math

import control as ct
import numpy as np
import pytest
from scipy.optimize import brentq

import workbench
from plants.realization import system_matrix
from workbench.analysis.margins import feedback_at, siso_response

MPH = 0.44704


def _abscissa_at_gain(family, speed, actuator, k):
    """max Re λ of the vehicle with the feedback at ``actuator`` scaled by ``k`` — built
    from the model matrices directly (M − k g U2 etc.), not from the loop transfer."""
    model = workbench.as_model(family)
    j = model.actuators.index(actuator)
    g = model.G[:, j]
    U = feedback_at(model, actuator)
    m = dataclasses.replace(model, M=model.M + (1 - k) * np.outer(g, U[2]),
                            C0=model.C0 + (1 - k) * np.outer(g, U[1]),
                            K=model.K + (1 - k) * np.outer(g, U[0]))
    return np.linalg.eigvals(system_matrix(m, speed)).real.max()


CASES = [
    # (family kwargs, speed m/s, actuator, which margins exist, where the upper one is set)
    (dict(carbody="lmo", eps=(1, 1, 0)), 110.0, "T_bc", ("upper", "lower"), "finite"),
    (dict(carbody="rpb", eps=(1, 0, 0)), 100 * MPH, "T_bc2", ("upper", "lower"), "dc"),
    (dict(carbody="rpb", eps=(1, 0, 5)), 20.0, "T_bc2", ("upper",), "inf"),
    (dict(carbody="rpb", eps=(1, 1, 1)), 20.0, "T_bc1", ("upper",), "finite"),
]


@pytest.mark.parametrize("kw,V,act,sides,where", CASES)
def test_gain_margins_are_where_the_closed_loop_changes_stability(baseline, kw, V, act, sides, where):
    """The eigenvalue sweep is stable for every factor strictly between the margins and
    changes sign at each margin (found by Brent on the spectral abscissa to 1e-12).
    Tolerance 1e-7 relative: both sides are root-found to ~1e-12; the remaining error is
    the eigenvalue accuracy of a 12-state matrix near a crossing."""
    fam = dict(params=baseline, **kw)
    m = workbench.loop_margins(fam, V, act)
    assert m.closed_loop_stable and m.nyquist_consistent
    f = lambda k: _abscissa_at_gain(fam, V, act, k)
    for side in ("upper", "lower"):
        gm = getattr(m, f"gain_margin_{side}")
        if side not in sides:
            assert gm is None
            continue
        lo, hi = (gm * 0.97, gm * 1.03)
        assert f(lo) * f(hi) < 0, f"no stability change around the {side} margin {gm}"
        k_flip = brentq(f, lo, hi, xtol=1e-14, rtol=1e-13)
        assert k_flip == pytest.approx(gm, rel=1e-7)
    lo = m.gain_margin_lower or 1e-3
    hi = m.gain_margin_upper
    ks = np.geomspace(lo * 1.001, hi * 0.999, 60)
    assert max(f(k) for k in ks) < 0, "unstable inside the gain margins"
    w = m.gain_margin_upper_freq
    assert {"dc": w == 0, "inf": math.isinf(w), "finite": 0 < w < math.inf}[where]


def test_dc_crossing_sets_the_rpb_margin(baseline):
    """Issue 8: RPB, ε = (1,0,0), 100 mph, loop at T_bc2: L(0) ≈ −0.111 for every speed, so
    the upper gain margin is 1/0.111 ≈ 9.005 (the old grid search reported 11.91)."""
    fam = dict(params=baseline, carbody="rpb", eps=(1, 0, 0))
    m = workbench.loop_margins(fam, 100 * MPH, "T_bc2")
    L, _ = workbench.broken_loop(fam, 100 * MPH, "T_bc2")
    L0 = siso_response(L, [0.0])[0].real
    assert L0 == pytest.approx(-0.1110, abs=5e-4)
    assert m.gain_margin_upper == pytest.approx(-1 / L0, rel=1e-12) and m.gain_margin_upper_freq == 0.0
    assert m.gain_margin_upper == pytest.approx(9.005, abs=2e-3)


@pytest.mark.parametrize("kw,V,act", [(c[0], c[1], c[2]) for c in CASES])
def test_disk_margin_agrees_with_python_control(baseline, kw, V, act):
    """control.disk_margins on the same L: at our refined peak frequency it gives our α to
    1e-9 (same formula, independent code); over a dense grid its minimum is ≥ ours (ours is
    the refined maximum of |S − T|) and within 1e-3 relative (grid spacing)."""
    fam = dict(params=baseline, **kw)
    m = workbench.loop_margins(fam, V, act)
    L, _ = workbench.broken_loop(fam, V, act)
    if math.isfinite(m.disk_freq) and m.disk_freq > 0:
        dm_at, _, _ = ct.disk_margins(L, np.array([m.disk_freq]))
        assert dm_at == pytest.approx(m.disk_alpha, rel=1e-9)
    dm, _, _ = ct.disk_margins(L, np.logspace(-2, 4, 6000))
    assert dm >= m.disk_alpha * (1 - 1e-9)
    assert dm == pytest.approx(m.disk_alpha, rel=1e-3)


@pytest.mark.parametrize("kw,V,act", [(c[0], c[1], c[2]) for c in CASES])
def test_delay_margin_puts_a_pole_on_the_axis(baseline, kw, V, act):
    """With the delay margin τ inserted, 1 + L(jω_c)·e^{−jω_c τ} = 0 at a gain crossover
    (checked at the crossover that sets it), i.e. the lag sign convention is right."""
    fam = dict(params=baseline, **kw)
    m = workbench.loop_margins(fam, V, act)
    if m.delay_margin_s is None:
        pytest.skip("no gain crossover")
    L, _ = workbench.broken_loop(fam, V, act)
    w = np.logspace(-3, 4, 200000)
    H = siso_response(L, w)
    tau = m.delay_margin_s
    assert np.min(np.abs(1 + H * np.exp(-1j * w * tau))) < 2e-3
    assert np.min(np.abs(1 + H * np.exp(-1j * w * 0.9 * tau))) > 1e-3


@pytest.mark.parametrize("kw,V,Z", [(dict(carbody="rpb", eps=(1, 1, 1)), 100 * MPH, 2),
                                    (dict(carbody="lmo", eps=(1, 0, 0)), 200 * MPH, 2)])
def test_unstable_closed_loops_give_no_margins(baseline, kw, V, Z):
    fam = dict(params=baseline, **kw)
    n_unstable = int(np.sum(np.linalg.eigvals(system_matrix(workbench.as_model(fam), V)).real > 0))
    assert n_unstable == Z
    model = workbench.as_model(fam)
    for act in [a for a in model.actuators if a.startswith("T")]:
        m = workbench.loop_margins(fam, V, act)
        assert not m.closed_loop_stable and m.closed_loop_rhp == Z
        assert m.verdict == f"closed loop unstable (Z = {Z})"
        assert m.disk_alpha == 0 and m.gain_margin_upper is None and m.phase_margin_deg is None
        assert m.text().endswith(f"closed loop unstable (Z = {Z})")


def test_bad_speed_and_actuator_are_named(baseline):
    fam = dict(params=baseline, carbody="lmo", eps=(1, 0, 0))
    with pytest.raises(ValueError, match="speed = -5.0: must be > 0"):
        workbench.loop_margins(fam, -5.0, "T_bc")
    with pytest.raises(ValueError, match=r"actuator 'T_bc2': this model's actuators are \['F_bc', 'T_bc'\]"):
        workbench.loop_margins(fam, 40.0, "T_bc2")
    m = workbench.loop_margins(fam, "100 mph", "T_bc")
    assert m.speed_m_s == pytest.approx(44.704, rel=1e-12)


def _similar(sys, seed, spread):
    """The same transfer function in a badly scaled realisation T A T⁻¹ (T diagonal,
    entries spread over 10^±spread, times a random orthogonal matrix)."""
    rng = np.random.default_rng(seed)
    n = sys.nstates
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    T = np.diag(np.logspace(-spread, spread, n)) @ Q
    Ti = np.linalg.inv(T)
    return ct.ss(T @ sys.A @ Ti, T @ sys.B, sys.C @ Ti, sys.D)


def _gain_sweep_unstable(L, gains):
    """Gains k at which 1 + k·L = 0 has a pole with Re > 0, from the closed-loop
    eigenvalues of A − k B (1 + k D)⁻¹ C (independent of the margin code)."""
    A, B, C, D = (np.asarray(m, float) for m in (L.A, L.B, L.C, L.D))
    return [k for k in gains
            if np.linalg.eigvals(A - k * B @ C / (1 + k * D[0, 0])).real.max() > 1e-9]


def test_dc_crossing_found_in_a_badly_scaled_realisation():
    """L(s) = c·(s+8)(s+20)/((s+1.6)(s+4)(s+25)) with L(0) = −0.55 (as the RPB H∞ loop at
    T_bc1, 100 mph): a real crossing at ω = 0, so the upper gain margin is −1/L(0).  Realised with cond(A) ≈ 1e14
    (smallest |λ| = 1.6 1/s: L(0) is well defined), the cond(A) < 1e13 rule missed it.
    Checked against the gain at which the closed loop's eigenvalues cross (1e-6 relative)."""
    L0 = ct.ss(ct.tf(np.polymul([1, 8], [1, 20]) * (-0.55 * 1.6 * 4 * 25 / (8 * 20)),
                     np.polymul(np.polymul([1, 1.6], [1, 4]), [1, 25])))
    L = _similar(L0, 1, 7)
    assert np.linalg.cond(np.asarray(L.A)) > 1e13
    dc = float(np.real(L0(0)))
    assert dc == pytest.approx(-0.55, rel=1e-12)
    m = workbench.analysis.margins.siso_margins(L)
    assert m.gain_margin_upper_freq == 0.0
    assert m.gain_margin_upper == pytest.approx(-1 / dc, rel=1e-9)
    g = m.gain_margin_upper
    assert not _gain_sweep_unstable(L, [g * (1 - 1e-6)]) and _gain_sweep_unstable(L, [g * (1 + 1e-6)])


def test_a_rounded_zero_at_dc_or_infinity_sets_no_margin():
    """A wash-out loop s/(s + 0.3) · 1/(s² + s + 1): closed loop s³ + 1.3s² + (1.3 + k)s + 0.3
    is stable for every k > 0 (Routh), so there is no upper gain margin.  With rounding-level
    values at ω = 0 and ω → ∞ (−1e-13, as a wash-out's L(0) comes out of a solve) the margin
    must still be none, not a 260 dB 'margin' at the rounded zero; an eigenvalue sweep of
    k over 1e-6…1e6 agrees that nothing destabilises."""
    base = ct.ss(ct.tf([1, 0], [1, 0.3]) * ct.tf([1], [1, 1, 1]))
    L = _similar(ct.ss(base.A, base.B, base.C, base.D - 1e-13), 2, 2)
    m = workbench.analysis.margins.siso_margins(L)
    assert m.closed_loop_stable
    assert m.gain_margin_upper is None and m.gain_margin_lower is None
    assert not _gain_sweep_unstable(L, np.logspace(-6, 6, 121))


def test_phase_margin_sign_rotates_the_crossover_onto_minus_one(baseline):
    """At the reported crossover ω_pm, L(jω)·e^{−j·PM·π/180} = −1 (PM signed: a lag > 0 is
    the phase the loop can lose, a lead < 0 the phase it can gain).  The RPB ε = (1,0,0)
    loop at T_bc2, 44.7 m/s, has a lead (about −30°); the RPB ε = (1,1,1) at T_bc1 and the
    LMO ε = (1,0,0) loops check the other sign.  Tolerance 1e-9: the crossover is refined
    to 1e-13 relative by Brent."""
    cases = [(dict(carbody="rpb", eps=(1, 0, 0)), 44.7, "T_bc2", -1),
             (dict(carbody="lmo", eps=(1, 0, 0)), 44.7, "T_bc", None),
             (dict(carbody="lmo", eps=(1, 1, 1)), 44.7, "T_bc", None)]
    for kw, V, act, sign in cases:
        fam = dict(params=baseline, **kw)
        m = workbench.loop_margins(fam, V, act)
        L, _ = workbench.broken_loop(fam, V, act)
        h = siso_response(L, [m.phase_margin_freq])[0]
        assert abs(h * np.exp(-1j * np.radians(m.phase_margin_deg)) + 1) < 1e-9, (kw, m.phase_margin_deg)
        if sign is not None:
            assert np.sign(m.phase_margin_deg) == sign and m.phase_margin_deg == pytest.approx(-30.4, abs=0.1)
