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
from workbench import as_model
from workbench.certificates import piecewise
from workbench.certificates.certified_bound import largest_certified
from workbench.certificates.certify import certify

SAVED = "reports/designs/controllers/whole-range-scheduled-rpb-vertex{}.mat"


def _family(A0, A1):
    """A(s) = (1 − s)·A0 + s·A1, batched over s."""
    def at(s):
        s = np.asarray(s, float)[:, None, None]
        return (1.0 - s) * A0 + s * A1
    return at


def _random_segment(margin, n=6):
    """A(s) between two random matrices shifted so that max Re λ = −margin at each end."""
    rng = np.random.default_rng(3)
    A0 = -np.eye(n) + 0.8 * rng.standard_normal((n, n))
    A0 -= (np.linalg.eigvals(A0).real.max() + margin) * np.eye(n)
    A1 = A0 + 1.5 * rng.standard_normal((n, n))
    A1 -= (np.linalg.eigvals(A1).real.max() + margin) * np.eye(n)
    return _family(A0, A1)


def test_bound_of_every_piece_lies_above_the_sampled_inequality():
    """A stable segment whose vertices need different P: every piece's stated bound must
    dominate λmax(A(t)ᵀP(t) + P(t)A(t)) sampled at 41 points inside it (relative to the
    same scale), and the breakpoints satisfy the Lyapunov equation (L = −I)."""
    n = 6
    at = _random_segment(0.3, n)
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


def test_bound_is_attained_at_the_worst_pieces_midpoint():
    """L = −I at both breakpoints, so L(t) = −I − t(1−t)L₂ and the bound −1 + max(0, −λmin L₂)/4
    is attained at t = ½: the stated bound equals the inequality at the worst piece's
    midpoint (a looser or an unsound constant in place of 1/4 changes it)."""
    at = _random_segment(0.3)
    res = piecewise.solve(at, 0.0, 1e-9)
    a, b = res["worst_piece"]
    m = np.array([0.5 * (a + b)])
    A, Pm = at(m)[0], piecewise.at_points(res, m)[0]
    i, j = (list(res["s"]).index(x) for x in (a, b))
    scale = 2 * max(np.linalg.norm(at([x])[0], 2) * np.linalg.norm(res["P"][k], 2) for k, x in ((i, a), (j, b)))
    assert -np.linalg.eigvalsh(A.T @ Pm + Pm @ A)[-1] / scale == pytest.approx(res["margins"]["bound:lyapunov"],
                                                                              rel=1e-6)


def test_decay_rate_shifts_the_lyapunov_equation():
    """With α̂ = 0.2 every breakpoint solves (A + α̂I)ᵀP + P(A + α̂I) = −I (Re λ ≤ −0.5 here);
    α̂ above the segment's decay (0.5 at its ends) is refused."""
    at = _random_segment(0.5)
    res = piecewise.solve(at, 0.2, 1e-9)
    assert res["P"] is not None
    for s, P in zip(res["s"], res["P"]):
        A = at([s])[0] + 0.2 * np.eye(6)
        np.testing.assert_allclose(A.T @ P + P @ A, -np.eye(6), atol=1e-9)
    assert piecewise.solve(at, 0.55, 1e-9)["P"] is None


def test_a_wrong_P_is_refused_by_the_dense_grid_recheck(baseline, monkeypatch):
    """The pieces' bounds are computed inside the solve; the dense grid re-checks the P
    handed back: the breakpoints' P in reverse order is not a certificate, and it says so."""
    import importlib
    certify_module = importlib.import_module("workbench.certificates.certify")
    real = piecewise.solve

    def reversed_p(*a, **k):
        res = real(*a, **k)
        res["P"] = res["P"][::-1].copy()
        return res
    fam = dict(params=baseline)
    good = certify(fam, speed_range=(5.0, 80.0), lyapunov="piecewise")
    assert good.certified and good.margins["grid:lyapunov"] >= good.threshold
    monkeypatch.setattr(certify_module.piecewise, "solve", reversed_p)
    bad = certify(fam, speed_range=(5.0, 80.0), lyapunov="piecewise")
    assert not bad.certified and any("grid:lyapunov" in r for r in bad.reasons)


def test_speeds_uniform_in_v_catch_a_band_the_theta_levels_miss(baseline):
    """n_grid = 4 over 20–470 ft/s: the θ-uniform levels (470, 55, 29, 20 ft/s) miss the
    96–237 ft/s band of ε = (1,1,1) on the RPB; the V-uniform 170 ft/s lies in it."""
    c = certify(dict(params=baseline, carbody="rpb", eps=(1.0, 1.0, 1.0)), speed_range=("20 ft/s", "470 ft/s"),
                n_grid=4)
    assert c.status == "not attempted" and 96 < c.grid["max_real_at_speed_m_s"] / FT < 237
    assert c.grid["max_real_pole_1_s"] > 0


def test_piecewise_half_plane_gives_zero_damping_in_one_solve(baseline):
    """largest_certified on the committed scheduled RPB law: the cone needs the SDP forms,
    so a loop the piecewise form certifies reports ζ = 0 without bisecting."""
    Ks = [(float(scipy.io.loadmat(SAVED.format(v))["theta"].squeeze()), load_controller(SAVED.format(v)))
          for v in (1, 2)]
    b = largest_certified(dict(params=baseline, carbody="rpb"), ScheduledController(Ks), ("10 ft/s", "600 ft/s"),
                          quantity="damping", steps=2, lyapunov="piecewise")
    assert b.value == 0.0 and b.n_solves == 1
    assert b.certificate.lyapunov == "piecewise" and b.certificate.damping is None
    assert "No damping cone ζ > 0 is certified" in b.text()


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
