"""The piecewise-affine Lyapunov certificate (no SDP), against independent checks.

Each verdict is compared with something the piecewise code does not compute: the closed
loop's eigenvalues assembled afresh at speeds uniform in V, a sampled λmax of the Lyapunov
inequality inside every piece (the bound must lie above it), and a matrix family with a
known unstable band between stable vertices."""
import re as re_

import numpy as np
import pytest
import scipy.io
from dense_grid import FT, dense

from controllers.design import ScheduledController
from controllers.io import load_controller
from plants import ModelError
from plants.realization import system_matrix
from workbench import as_model, piecewise
from workbench.certify import certify

SAVED = "reports/designs/controllers/whole-range-scheduled-rpb-vertex{}.mat"


def _family(A0, A1):
    """A(s) = (1 − s)·A0 + s·A1, batched over s."""
    def at(s):
        s = np.asarray(s, float)[:, None, None]
        return (1.0 - s) * A0 + s * A1
    return at


def test_bound_of_every_piece_lies_above_the_sampled_inequality():
    """A stable segment whose vertices need different P: every piece's stated bound must
    dominate λmax(A(t)ᵀP(t) + P(t)A(t)) sampled at 41 points inside it (relative to the
    same scale), and the breakpoints satisfy the Lyapunov equation (L = −I)."""
    rng = np.random.default_rng(3)
    n = 6
    A0 = -np.eye(n) + 0.8 * rng.standard_normal((n, n))
    A0 -= (np.linalg.eigvals(A0).real.max() + 0.3) * np.eye(n)
    A1 = A0 + 1.5 * rng.standard_normal((n, n))
    A1 -= (np.linalg.eigvals(A1).real.max() + 0.3) * np.eye(n)
    at = _family(A0, A1)
    S = np.linspace(0, 1, 4001)
    assert np.linalg.eigvals(at(S)).real.max() < 0           # stable on the whole segment
    res = piecewise.solve(at, 0.0, 1e-9)
    assert res["P"] is not None and res["pieces"] >= 1
    s, P = res["s"], res["P"]
    for k in range(len(s)):
        A = at([s[k]])[0]
        np.testing.assert_allclose(A.T @ P[k] + P[k] @ A, -np.eye(n), atol=1e-9)
    for k in range(len(s) - 1):
        t = np.linspace(s[k], s[k + 1], 41)
        A, Pt = at(t), piecewise.at_points(res, t)
        L = np.swapaxes(A, 1, 2) @ Pt + Pt @ A
        scale = 2 * max(np.linalg.norm(at([x])[0], 2) * np.linalg.norm(P[j], 2)
                        for j, x in ((k, s[k]), (k + 1, s[k + 1])))
        sampled = -np.linalg.eigvalsh(L)[:, -1].max() / scale
        assert sampled >= res["margins"]["bound:lyapunov"] * (1 - 1e-9)


def test_unstable_band_between_stable_vertices_is_refused():
    """A0 = [[−1, 10], [0, −1]] and its transpose are Hurwitz; their midpoint
    [[−1, 5], [5, −1]] has eigenvalue 4.  No P can exist; the bisection must say so."""
    A0 = np.array([[-1.0, 10.0], [0.0, -1.0]])
    res = piecewise.solve(_family(A0, A0.T), 0.0, 1e-9)
    assert res["P"] is None and "not Hurwitz" in res["status"] and res["worst_piece"][0] == res["worst_piece"][1]


def test_narrow_unstable_band_off_the_dyadic_breakpoints_is_refused():
    """A(s) = [[−a, (s − c) + δ], [δ − (s − c), −a]] has eigenvalues −a ± sqrt(δ² − (s − c)²):
    unstable only for |s − c| < sqrt(δ² − a²) = 1.7e-3 around c = 1/3 (not a breakpoint of
    the bisection), stable elsewhere, and stable at both vertices."""
    a, d, c = 1e-3, 2e-3, 1.0 / 3.0
    at = _family(np.array([[-a, -c + d], [d + c, -a]]), np.array([[-a, 1 - c + d], [d - 1 + c, -a]]))
    S = np.linspace(0, 1, 200001)
    re = np.linalg.eigvals(at(S)).real.max(axis=1)
    band = S[re > 0]
    assert re[0] < 0 and re[-1] < 0 and band.min() > c - 2e-3 and band.max() < c + 2e-3
    res = piecewise.solve(at, 0.0, 1e-9, max_pieces=256)
    assert res["P"] is None


def test_rpb_scheduled_controller_is_certified_where_the_dense_grid_is_stable(baseline):
    """The committed whole-range scheduled RPB controller (its SDP certificate fails on
    this 44-state closed loop) is certified over 10–600 ft/s by the piecewise form, and an
    independent 1,500-speed eigenvalue grid, uniform in V, agrees."""
    Ks = [(float(scipy.io.loadmat(SAVED.format(v))["theta"].squeeze()), load_controller(SAVED.format(v)))
          for v in (1, 2)]
    S = ScheduledController(Ks)
    fam = dict(params=baseline, carbody="rpb")
    c = certify(fam, S, ("10 ft/s", "600 ft/s"), lyapunov="piecewise")
    assert c.certified, c.text()
    assert c.lyapunov == "piecewise" and c.min_margin >= c.threshold
    assert len(c.breakpoints_m_s) == len(c.P) >= 2
    assert c.breakpoints_m_s[0] == pytest.approx(600 * FT) and c.breakpoints_m_s[-1] == pytest.approx(10 * FT)
    assert dense(fam, (10 * FT, 600 * FT), S, n=1500)[0] < 0
    # the breakpoints' P re-checked from matrices assembled afresh at the breakpoint speeds
    s, w0 = c.state_scale, c.time_scale_1_s
    for V, P in list(zip(c.breakpoints_m_s, c.P))[::17]:
        A = system_matrix(as_model(dict(fam, controller=S(V))), V) / s[:, None] * s[None, :] / w0
        np.testing.assert_allclose(A.T @ P + P @ A, -np.eye(len(P)), atol=1e-8)
    assert "piecewise affine in 1/V" in c.text() and c.to_dict()["pieces"] == len(c.P) - 1


def test_unstable_band_missed_by_a_sparse_grid_is_still_refused(baseline):
    """ε = (1,1,1) on the RPB is unstable between 96 and 237 ft/s; over 20–470 ft/s a
    3-level grid (20, 38.4 and 470 ft/s uniform in θ, 245 ft/s uniform in V) misses the
    band, so the verdict rests on the piecewise form alone."""
    fam = dict(params=baseline, carbody="rpb", eps=(1.0, 1.0, 1.0))
    c = certify(fam, speed_range=("20 ft/s", "470 ft/s"), lyapunov="piecewise", n_grid=3)
    assert c.grid["n_points"] == 4 and c.grid["max_real_pole_1_s"] < 0      # the sparse grid saw nothing
    why = " ".join(c.reasons)
    assert not c.certified and "between the dense grid's points" in why
    # the counter-example it names lies in the unstable band, with a positive real part
    ft_s, re = re_.search(r"\(([\d.]+) ft/s\).*max Re λ = ([-\d.e+]+) 1/s", why).groups()
    assert 96 < float(ft_s) < 237 and float(re) > 0
    assert dense(fam, (100 * FT, 230 * FT), n=50)[0] > 0


def test_piecewise_refuses_damping_and_parameter_boxes(baseline):
    with pytest.raises(ModelError, match="piecewise.*not with damping"):
        certify(dict(params=baseline), speed_range=(5.0, 80.0), lyapunov="piecewise", damping=0.01)
    with pytest.raises(ModelError, match="params_box"):
        certify(dict(params=baseline), speed_range=(5.0, 80.0), lyapunov="piecewise",
                params_box={"f": (0.5 * baseline.f, 1.5 * baseline.f)})
