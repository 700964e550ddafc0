"""Vertex LMI certificates over a speed interval, against dense eigenvalue grids.

Every verdict is checked by a path that does not use the LMI: the eigenvalues of the
closed loop assembled afresh at 2000 speeds (uniform in V, so not the certificate's own
θ grid).  Critical speeds quoted: passive RC-LMO loses stability at 89.5 m/s (293.7 ft/s);
ε = (1, 1, 1) on the RPB is unstable between 96 and 237 ft/s."""
import control as ct
import numpy as np
import pytest
from dense_grid import FT, dense

from controllers import gains_controller, relative_steering, steering_scale
from controllers.design import ScheduledController
from plants import ModelError
from plants.realization import system_matrix
from workbench import as_model
from workbench.certificates import lyapunov as lmi
from workbench.certificates.certified_bound import largest_certified
from workbench.certificates.certify import certify
from workbench.certificates.affine import balancing, scaled
from workbench.closedloop import closed_loop


@pytest.fixture(scope="module")
def lag_controller(baseline):
    """A dynamic controller: relative steering through a first-order lag (τ = 10 ms)."""
    k = steering_scale(baseline)
    return ct.ss([[-100.0]], [[100.0, 0.0]], [[-k]], [[0.0, -0.1 * k]], inputs=["dy_rel", "dv_rel"],
                 outputs=["T_bc"], name="lag")


STABLE = {
    "passive RC-LMO 5-80 m/s": (lambda p, r: dict(params=p), (5.0, 80.0)),
    "passive RIW-LMO 5-150 m/s": (lambda p, r: dict(params=r, truck="riw"), (5.0, 150.0)),
    "steering (1,1,0) LMO 5-150 m/s": (lambda p, r: dict(params=p, eps=(1.0, 1.0, 0.0)), (5.0, 150.0)),
}


@pytest.mark.parametrize("case", list(STABLE))
def test_certified_where_the_dense_grid_is_stable(case, baseline, riw_baseline):
    make, rng = STABLE[case]
    fam = make(baseline, riw_baseline)
    c = certify(fam, speed_range=rng)
    assert c.certified, c.text()
    assert not c.reasons and c.min_margin >= c.threshold
    abscissa, _ = dense(fam, rng)
    assert abscissa < 0
    # the certificate's own grid saw the same sign
    assert c.grid["max_real_pole_1_s"] < 0


def test_unstable_inside_the_range_is_not_certified_although_both_vertices_are_stable(baseline):
    fam = dict(params=baseline, carbody="rpb", eps=(1.0, 1.0, 1.0))
    lo, hi = 50 * FT, 300 * FT
    vertices = system_matrix(as_model(fam), np.array([lo, hi]))
    assert np.all(np.linalg.eigvals(vertices).real.max(axis=1) < 0)      # stable at both ends
    c = certify(fam, speed_range=("50 ft/s", "300 ft/s"))
    assert not c.certified
    assert c.speed_range_m_s == pytest.approx((lo, hi), rel=1e-15)
    # the dense grid places the unstable band at 96-237 ft/s
    assert dense(fam, (100 * FT, 230 * FT), n=200)[0] > 0
    assert dense(fam, (lo, 95 * FT), n=200)[0] < 0 and dense(fam, (238 * FT, hi), n=200)[0] < 0
    assert any("dense eigenvalue grid" in r for r in c.reasons) and c.status == "not attempted"


def test_passive_rc_lmo_beyond_its_critical_speed_is_not_certified(baseline):
    fam = dict(params=baseline)
    c = certify(fam, speed_range=(5.0, 120.0))
    assert not c.certified and dense(fam, (5.0, 120.0))[0] > 0
    assert 89.0 < c.grid["max_real_at_speed_m_s"] <= 120.0


@pytest.mark.parametrize("which, rng", [("steering", (5.0, 150.0)), ("lag", (5.0, 150.0)),
                                        ("rpb_accel", (50 * FT, 300 * FT)), ("rpb_accel", (5.0, 25.0))])
def test_vertex_certificate_agrees_with_the_dense_grid(which, rng, baseline, lag_controller):
    """Three controllers given as StateSpace (static relative steering, a dynamic lag, and
    a law on acceleration sensors, which changes M but keeps A affine in 1/V)."""
    if which == "steering":
        fam, K = dict(params=baseline), gains_controller(relative_steering(baseline, (1, 1, 0)), "lmo")
    elif which == "lag":
        fam, K = dict(params=baseline), lag_controller
    else:
        fam, K = dict(params=baseline, carbody="rpb"), gains_controller(relative_steering(baseline, (1, 1, 1)), "rpb")
    c = certify(fam, K, rng)
    assert c.affinity_error < 1e-12
    assert c.certified == (dense(fam, rng, K)[0] < 0)


def test_margins_recompute_from_the_returned_P(baseline):
    fam = dict(params=baseline)
    c = certify(fam, speed_range=(5.0, 80.0), lyapunov="affine")
    assert c.certified and c.lyapunov == "affine"
    # vertex matrices afresh, scaled by the recorded similarity and time scale
    A = system_matrix(as_model(fam), np.array([80.0, 5.0]))
    np.testing.assert_array_equal(A, c.A_vertices)
    s, w0 = c.state_scale, c.time_scale_1_s
    Ah = A / s[:, None] * s[None, :] / w0
    P = c.P
    for v, label in enumerate(("V_hi", "V_lo")):
        assert np.allclose(P[v], P[v].T, rtol=0, atol=0)
        ev = np.linalg.eigvalsh(P[v])
        assert c.margins[f"P@{label}"] == pytest.approx(ev[0] / ev[-1], rel=1e-9)
        L = Ah[v].T @ P[v] + P[v] @ Ah[v]
        scale = 2 * np.linalg.norm(Ah[v], 2) * np.linalg.norm(P[v], 2)
        assert c.margins[f"lyapunov@{label}"] == pytest.approx(-np.linalg.eigvalsh(L)[-1] / scale, rel=1e-9)
    dA, dP = Ah[1] - Ah[0], P[1] - P[0]
    L2 = dA.T @ dP + dP @ dA
    assert np.linalg.eigvalsh(L2)[0] >= -1e-12 * 2 * np.linalg.norm(dA, 2) * np.linalg.norm(dP, 2)
    # P(θ) affine in θ satisfies the Lyapunov inequality on an independent grid of speeds
    V = np.linspace(5.0, 80.0, 97)
    u = (1 / V - 1 / 80.0) / (1 / 5.0 - 1 / 80.0)
    Ag = system_matrix(as_model(fam), V) / s[:, None] * s[None, :] / w0
    for a, x in zip(Ag, u):
        Px = (1 - x) * P[0] + x * P[1]
        assert np.linalg.eigvalsh(a.T @ Px + Px @ a)[-1] < 0


def test_common_P_is_tried_first_and_recorded(baseline, riw_baseline):
    riw = certify(dict(params=riw_baseline, truck="riw"), speed_range=(5.0, 150.0))
    assert riw.certified and riw.lyapunov == "common" and len(riw.attempts) == 1
    np.testing.assert_array_equal(riw.P[0], riw.P[1])
    rc = certify(dict(params=baseline), speed_range=(5.0, 80.0))
    assert rc.certified and rc.lyapunov == "affine"
    assert [a["lyapunov"] for a in rc.attempts] == ["common", "affine"]
    assert not certify(dict(params=baseline), speed_range=(5.0, 80.0), lyapunov="common").certified


def test_recheck_catches_a_dropped_multiconvexity_constraint(baseline):
    """Without L₂ ⪰ 0 the vertex LMIs of the RPB ε = (1,1,1) are feasible (both vertices
    are stable), yet the re-check's exact bound and the dense grid refuse it."""
    V = np.linspace(300 * FT, 50 * FT, 200)
    A = closed_loop(dict(params=baseline, carbody="rpb", eps=(1, 1, 1))).exact_matrices(V)
    s, w0 = balancing(A[[0, -1]])
    Ah = scaled(A, s, w0)
    sol = lmi.solve(Ah[[0, -1]][:, None], 0.0, None, "affine", "CLARABEL", multiconvexity=False)
    m = lmi.vertex_margins(Ah[[0, -1]][:, None], sol["P"], 0.0, None, "affine")
    assert sol["t"] < 0 and m["lyapunov@0,0"] > 1e-9 and m["lyapunov@1,0"] > 1e-9
    assert m["multiconvexity:lyapunov@0"] < 0 and m["bound:lyapunov"] < 0
    u = ((1 / V - 1 / V[0]) / (1 / V[-1] - 1 / V[0]))[:, None, None]
    assert lmi.grid_margins(Ah, (1 - u) * sol["P"][0] + u * sol["P"][1], 0.0, None)["grid:lyapunov"] < 0


def test_certified_decay_rate_bounds_the_dense_abscissa(baseline):
    fam = dict(params=baseline)
    c = certify(fam, speed_range=(5.0, 80.0), decay_rate=0.08)
    assert c.certified, c.text()
    assert dense(fam, (5.0, 80.0))[0] <= -0.08
    no = certify(fam, speed_range=(5.0, 80.0), decay_rate=0.1)       # abscissa is −0.089 1/s at 5 m/s
    assert not no.certified


def test_certified_damping_bounds_the_dense_damping(baseline):
    fam = dict(params=baseline)
    c = certify(fam, speed_range=(5.0, 80.0), damping=0.02)
    assert c.certified, c.text()
    assert dense(fam, (5.0, 80.0))[1] >= 0.02
    assert not certify(fam, speed_range=(5.0, 80.0), damping=0.03).certified   # grid min ζ is 0.023


def test_largest_certified_damping_is_below_and_close_to_the_grid(baseline):
    b = largest_certified(dict(params=baseline), speed_range=(5.0, 80.0), quantity="damping", steps=4)
    zmin = dense(dict(params=baseline), (5.0, 80.0))[1]
    assert b.value is not None and b.certificate.certified
    assert b.certificate.damping == b.value
    assert 0.85 * zmin < b.value < zmin
    assert "LMI infeasible at the requested ζ = 0.03" in b.text(requested=0.03)


def test_largest_certified_reuses_the_callers_half_plane_certificate(baseline, monkeypatch):
    fam = dict(params=baseline)
    c = certify(fam, speed_range=(5.0, 80.0))
    a = largest_certified(fam, speed_range=(5.0, 80.0), quantity="damping", steps=3)
    import workbench.certificates.certified_bound as cb
    calls, real = [], cb.certify
    monkeypatch.setattr(cb, "certify", lambda *x, **k: calls.append(k) or real(*x, **k))
    b = largest_certified(fam, speed_range=(5.0, 80.0), quantity="damping", steps=3, base=c)
    assert (a.value, a.bracket, a.n_solves) == (b.value, b.bracket, b.n_solves)
    assert len(calls) == 3 and all(k["damping"] > 0 for k in calls)     # the half-plane is not solved again
    monkeypatch.undo()
    with pytest.raises(ModelError, match="base: expected the certificate"):     # another region
        largest_certified(fam, speed_range=(5.0, 80.0), quantity="damping", steps=3,
                          base=certify(fam, speed_range=(5.0, 80.0), decay_rate=0.01))
    with pytest.raises(ModelError, match="same closed loop and speed range"):
        largest_certified(fam, speed_range=(5.0, 70.0), quantity="damping", steps=3, base=c)


def test_scheduled_controller_on_displacement_and_rate_is_affine_and_certified(baseline):
    K1 = gains_controller(relative_steering(baseline, (1, 1, 0)), "lmo", name="k")
    K2 = gains_controller(relative_steering(baseline, (2, 0.5, 0)), "lmo", name="k")
    S = ScheduledController([(1 / 150, K1), (1 / 20, K2)])
    c = certify(dict(params=baseline), S, (20.0, 150.0), n_grid=50)
    assert c.affinity_error < 1e-12
    assert c.certified and dense(dict(params=baseline), (20.0, 150.0), S, n=300)[0] < 0


def test_scheduled_controller_on_acceleration_is_refused(baseline):
    K1 = gains_controller(relative_steering(baseline, (1, 1, 0.5)), "lmo", name="k")
    K2 = gains_controller(relative_steering(baseline, (2, 0.5, 1)), "lmo", name="k")
    S = ScheduledController([(1 / 150, K1), (1 / 20, K2)])
    with pytest.raises(ModelError, match=r"not affine in θ.*acceleration sensors \['da_rel'\]"):
        certify(dict(params=baseline), S, (20.0, 150.0), n_grid=20)


def test_box_in_speed_and_creep_coefficient(riw_baseline):
    f = riw_baseline.f
    fam = dict(params=riw_baseline, truck="riw")
    c = certify(fam, speed_range=(5.0, 150.0), params_box={"f": (0.5 * f, 1.5 * f)})
    assert c.certified, c.text()
    assert len(c.vertices) == 4 and c.affinity_error < 1e-12
    assert {v["label"] for v in c.vertices} == {"V_hi,f_lo", "V_hi,f_hi", "V_lo,f_lo", "V_lo,f_hi"}
    # independent: eigenvalues at creep coefficients between the box's grid levels
    for x in (0.5, 0.63, 0.9, 1.17, 1.5):
        assert dense(dict(fam, params=riw_baseline.replace(f=x * f)), (5.0, 150.0), n=300)[0] < 0


def test_box_refuses_a_parameter_that_is_not_multi_affine(baseline):
    with pytest.raises(ModelError, match=r"not multi-affine in \(θ = 1/V, m_b\)"):
        certify(dict(params=baseline), speed_range=(5.0, 80.0),
                params_box={"m_b": (0.5 * baseline.m_b, 1.5 * baseline.m_b)}, n_grid=10)


@pytest.mark.parametrize("kwargs, match", [
    (dict(speed_range=(80.0, 5.0)), "0 < V_lo < V_hi"),
    (dict(speed_range=(0.0, 80.0)), "speed = 0.0: must be > 0"),
    (dict(speed_range=(5.0, float("inf"))), "speed"),
    (dict(speed_range=None), "speed_range"),
    (dict(speed_range=(5.0, 80.0), lyapunov="quadratic"), "lyapunov = 'quadratic'"),
    (dict(speed_range=(5.0, 80.0), damping=1.0), "damping = 1.0"),
    (dict(speed_range=(5.0, 80.0), decay_rate=-0.1), "decay_rate = -0.1"),
    (dict(speed_range=(5.0, 80.0), solver="MOSEK_NOT_HERE"), "solver = 'MOSEK_NOT_HERE'"),
    (dict(speed_range=(5.0, 80.0), params_box={"mass": (1, 2)}), "unknown parameter 'mass'"),
    (dict(speed_range=(5.0, 80.0), params_box={"f": (2e7, 1e7)}), "lo < hi"),
    (dict(speed_range=(5.0, 80.0), params_box={"f": (-1.0, 1e7)}), "f = -1.0"),
])
def test_bad_arguments_name_themselves(kwargs, match, baseline):
    with pytest.raises(ValueError, match=match):
        certify(dict(params=baseline), **kwargs)


def test_controller_twice_is_an_error(baseline, lag_controller):
    with pytest.raises(ModelError, match="already has a 'controller'"):
        certify(dict(params=baseline, controller=lag_controller), lag_controller, (5.0, 80.0))


def test_result_is_data(baseline):
    c = certify(dict(params=baseline), speed_range=("5 m/s", "80 m/s"))
    d = c.to_dict()
    assert d["certified"] is True and d["speed_range_m_s"] == [5.0, 80.0]
    assert d["margins"] == c.margins and d["n_states"] == 6
    assert d["scaling"]["time_scale_1_s"] == c.time_scale_1_s
    # powers of two: the scaling is exact in float64
    assert np.all(np.log2(c.state_scale) == np.round(np.log2(c.state_scale)))
    assert "certified over 5–80 m/s" in c.text()


def test_dense_grid_backstop_refuses_a_p_that_only_the_vertices_accept(baseline, monkeypatch):
    """The dense-grid re-check is a required margin, not decoration: with the vertex and
    bound margins forced to pass (monkeypatched) and the solved P replaced by the identity
    — which is no Lyapunov matrix of the passive RC-LMO (lightly damped modes) — the grid
    margins computed with that P on the true closed-loop matrices are negative, so the
    verdict must be 'not certified' with the grid named as the reason."""
    real_solve = lmi.solve

    def identity_p(*args, **kwargs):
        sol = real_solve(*args, **kwargs)
        if sol["P"] is not None:
            sol = dict(sol, P=[np.eye(len(p)) for p in sol["P"]], t=-1.0)
        return sol

    def all_pass(A_vertices, P, alpha_hat, zeta, form):
        return {"P": 1.0, "lyapunov@0,0": 1.0, "lyapunov@1,0": 1.0}

    monkeypatch.setattr(lmi, "solve", identity_p)
    monkeypatch.setattr(lmi, "vertex_margins", all_pass)
    fam = dict(params=baseline, carbody="lmo")
    cert = certify(fam, speed_range=(10.0, 60.0), lyapunov="common")
    assert not cert.certified
    grid_keys = [k for k in cert.margins if k.startswith("grid:")]
    assert grid_keys and all(cert.margins[k] < 0 for k in grid_keys)
    assert any("grid:" in r for r in cert.reasons), cert.reasons


def test_certify_respects_the_work_size_cap(baseline, monkeypatch):
    """The dense check grid counts against the 'map_points' cap like any map: a cap below
    2·n_grid·5^k points is refused before any closed loop is assembled, naming the cap."""
    from plants import validation
    monkeypatch.setitem(validation.LIMITS, "map_points", 1000)
    with pytest.raises(validation.GridSizeError, match=r"certify: dense check grid .* 2,000 points exceeds the limit "
                                                   r"of 1,000 \('map_points'\)"):
        certify(dict(params=baseline, carbody="lmo"), speed_range=(10.0, 60.0), n_grid=1000)
