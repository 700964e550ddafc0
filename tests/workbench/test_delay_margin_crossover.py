"""The delay margin's own crossover (``LoopMargins.delay_margin_freq``): the delay it states
puts L on −1 at that frequency, it is the least lag/ω over an independent sweep of the gain
crossovers, and for a loop whose PM is a lead it is another crossover than the PM's."""
import numpy as np
import pytest

import plants
from plants.numerics.stability_margins import siso_margins
from workbench.analysis.margins import broken_loop

V = 44.704          # 100 mph, m/s


def _L(sys, w):
    """C (jωI − A)⁻¹ B + D by a direct solve (not plants.lti), SISO."""
    A, B, C, D = (np.asarray(x, float) for x in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    return np.array([(C @ np.linalg.solve(1j * x * np.eye(n) - A, B))[0, 0] + D[0, 0] for x in np.atleast_1d(w)])


@pytest.fixture(scope="module", params=["T_bc1", "T_bc2"])
def loop(request):
    """RC-RPB, steering ε = (1, 0, 0), each loop broken at its actuator at 100 mph: stable,
    PM a lead (−38.97° / −30.38°, issue 20)."""
    fam = dict(params=plants.thesis_baseline(), carbody="rpb", truck="rc", eps=(1.0, 0.0, 0.0))
    L, _ = broken_loop(fam, V, request.param)
    return L, siso_margins(L, actuator=request.param, speed_m_s=V)


def test_the_delay_margin_puts_L_on_minus_one_at_its_crossover(loop):
    L, m = loop
    w, tau = m.delay_margin_freq, m.delay_margin_s
    h = _L(L, w)[0]
    assert abs(abs(h) - 1) < 1e-9                                    # a gain crossover
    assert abs(h * np.exp(-1j * w * tau) + 1) < 1e-9                 # the delay τ puts L on −1 there


def test_the_delay_margin_is_the_least_lag_over_omega_of_an_independent_sweep(loop):
    """Crossovers of |L| = 1 located on a 40 000-point log grid by a direct solve and
    bisected: min lag/ω (lag in [0, 2π)) equals the stated delay margin to 1e-6 rel."""
    L, m = loop
    w = np.logspace(-3, 4, 40_000)
    g = np.abs(_L(L, w)) - 1
    best = np.inf
    for i in np.flatnonzero(np.sign(g[1:]) != np.sign(g[:-1])):
        a, b = w[i], w[i + 1]
        for _ in range(60):
            c = np.sqrt(a * b)
            a, b = (c, b) if np.sign(abs(_L(L, c)[0]) - 1) == np.sign(g[i]) else (a, c)
        x = np.sqrt(a * b)
        lag = np.angle(-_L(L, x)[0]) % (2 * np.pi)
        best = min(best, lag / x)
    assert m.delay_margin_s == pytest.approx(best, rel=1e-6)


def test_a_lead_pm_has_its_delay_margin_at_another_crossover(loop):
    _, m = loop
    assert m.phase_margin_deg < 0                                   # a lead
    assert abs(m.delay_margin_freq - m.phase_margin_freq) > 0.5 * m.phase_margin_freq
    assert m.to_dict()["delay_margin_freq"] == m.delay_margin_freq
