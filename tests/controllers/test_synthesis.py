"""Designs against independent computations: Riccati residuals, LQG separation, the H2
norm by two paths and by two solvers (LQG = H2 with the problem's own weights), H∞ γ by
two paths, loop-shaping margins on the exact path, closed-loop poles of the second-order
closure against a state-space interconnection, and bad input refused by name."""
import control as ct
import numpy as np
import pytest

import workbench
from controllers.design import (DesignProblem, SynthesisError, h2, hinf, lqg, lqr, loop_shaping,
                                reduce_order)
from controllers.design.norms import closed_loop, h2_frequency, h2_lyapunov
from plants import ModelError
from plants.realization import system_matrix


@pytest.fixture(scope="module")
def lmo100(baseline):
    return DesignProblem(baseline, "lmo", speed="100 mph")


@pytest.fixture(scope="module")
def designs(lmo100):
    return {"lqg": lqg(lmo100), "h2": h2(lmo100), "lqr": lqr(lmo100), "ls": loop_shaping(lmo100)}


def test_riccati_residuals_are_at_round_off(designs):
    """AᵀX + XA − XBR⁻¹BᵀX + Q = 0 (control) and its dual (filter), relative to the terms:
    a solved Riccati equation leaves round-off only (1e-10 allows for the 16–50 states)."""
    assert designs["lqr"].info["riccati_residual"] < 1e-10
    assert designs["lqg"].info["riccati_residual_control"] < 1e-10
    assert designs["lqg"].info["riccati_residual_filter"] < 1e-10


def test_lqg_poles_are_the_separation_union(lmo100, designs):
    """Closed-loop poles of plant + LQG (from the SI controller, an independent assembly)
    = eig(A − B2 K) ∪ eig(A − L C2) (separation principle), matched one to one."""
    from controllers.design.lqg import kalman
    from controllers.design.scaling import scale
    K = designs["lqg"].controller
    Acl = closed_loop(lmo100.blocks(), *(np.asarray(x, float) for x in (K.A, K.B, K.C, K.D)))[0]
    got = np.sort_complex(np.linalg.eigvals(Acl))
    sp = scale(lmo100)
    Ls = kalman(lmo100)[0]
    Ks = np.asarray(ct.lqr(sp.A, sp.B2, sp.C1.T @ sp.C1, sp.D12.T @ sp.D12)[0])
    want = np.sort_complex(np.concatenate([np.linalg.eigvals(sp.A - sp.B2 @ Ks), np.linalg.eigvals(sp.A - Ls @ sp.C2)]))
    from scipy.optimize import linear_sum_assignment
    cost = np.abs(got[:, None] - want[None, :])
    r, c = linear_sum_assignment(cost)
    assert np.max(cost[r, c] / np.maximum(1.0, np.abs(want[c]))) < 1e-6


def test_h2_norm_two_paths_and_two_solvers(lmo100, designs):
    """Lyapunov and frequency integration of the same closed loop agree to 1e-6; LQG with the
    problem's weights is the H2-optimal controller, so SB10HD and lqr+lqe give the same
    optimum to 1e-7; the full-state LQR bound is no larger."""
    for key in ("lqg", "h2"):
        h = designs[key].info["h2_norm"]
        assert h["frequency_integration"] == pytest.approx(h["lyapunov"], rel=1e-6)
    assert designs["h2"].info["h2_norm"]["lyapunov"] == pytest.approx(designs["lqg"].info["h2_norm"]["lyapunov"], rel=1e-7)
    assert designs["lqr"].info["h2_norm"]["lyapunov"] <= designs["h2"].info["h2_norm"]["lyapunov"] * (1 + 1e-9)


def test_hinf_gamma_is_recomputed_and_below_the_h2_design(lmo100, designs):
    d = hinf(lmo100)
    g = d.info["gamma_recomputed"]
    assert g["frequency_sweep"] == pytest.approx(g["slicot_ab13dd"], rel=1e-6)
    assert g["slicot_ab13dd"] <= d.info["gamma_solver"] * (1 + 1e-6)
    K = designs["h2"].controller
    from controllers.design.hinf import hinf_norm
    h2_inf = hinf_norm(*closed_loop(lmo100.blocks(), *(np.asarray(x, float) for x in (K.A, K.B, K.C, K.D))))
    assert g["slicot_ab13dd"] < h2_inf["slicot_ab13dd"]
    b = hinf(lmo100, method="bisection")
    assert b.info["gamma_recomputed"]["slicot_ab13dd"] == pytest.approx(g["slicot_ab13dd"], rel=2e-2)


def test_rpb_hinf_never_returns_an_unchecked_controller(baseline):
    """SB10AD's γ-iteration reports γ = 0.84 on the RPB at 100 mph while its controller
    achieves 86 (python-control #367's kind of failure): the re-check catches it and the
    SB10FD bisection's result is returned, its γ recomputed two ways."""
    d = hinf(DesignProblem(baseline, "rpb", speed="100 mph"), gamma_tol=5e-2)
    g = d.info["gamma_recomputed"]
    assert g["slicot_ab13dd"] <= d.info["gamma_solver"] * (1 + 1e-6)
    assert g["frequency_sweep"] == pytest.approx(g["slicot_ab13dd"], rel=1e-6)
    assert d.info["closed_loop_stable_design_model"]


def test_slicot_time_limit_gives_a_clear_error(lmo100):
    with pytest.raises(SynthesisError, match=r"did not finish within 1e-06 s"):
        hinf(lmo100, time_limit_s=1e-6)


def test_closure_poles_equal_a_state_space_interconnection(baseline, lmo100, designs):
    """Vehicle + controller poles two ways: the second-order closure (plants.feedback) and
    python-control's feedback of the vehicle's own state space with the controller (the
    delays are in the rail path and do not enter): 1e-7 relative, matched one to one."""
    from scipy.optimize import linear_sum_assignment
    for key in ("lqg", "ls"):
        K = designs[key].controller
        m = workbench.as_model(lmo100.family | {"controller": K})
        for V in (20.0, 44.704, 80.0):
            got = np.linalg.eigvals(system_matrix(m, V))
            G = lmo100.at(V).vehicle_plant(list(K.input_labels))
            cl = ct.feedback(G, K, sign=+1)                       # u = K y
            want = np.linalg.eigvals(np.asarray(cl.A))
            cost = np.abs(got[:, None] - want[None, :])
            r, c = linear_sum_assignment(cost)
            assert np.max(cost[r, c] / np.maximum(1.0, np.abs(want[c]))) < 1e-7


def test_loop_shaping_meets_its_spec_on_the_exact_path(lmo100, designs):
    """GM ≥ 6 dB both sides and PM ≥ 45° at the design speed, as the design says, and the
    same margins from workbench.loop_margins on the closed second-order model (to 1e-8);
    the wash-out leaves steady curving exactly the passive vehicle's."""
    d = designs["ls"]
    assert d.info["spec_met"]
    fam = lmo100.family | {"controller": d}
    m = workbench.loop_margins(fam, lmo100.speed, "T_bc")
    mine = d.info["margins_design_speed"]["T_bc"]
    assert m.phase_margin_deg == pytest.approx(mine["phase_margin_deg"], rel=1e-8)
    assert abs(m.phase_margin_deg) >= 45
    for g in (m.gain_margin_upper, m.gain_margin_lower):
        assert g is None or abs(20 * np.log10(g)) >= 6
    V = [30.0, 44.704, 80.0]
    passive = workbench.steady_curving(lmo100.family, V).yR[""]
    active = workbench.steady_curving(fam, V).yR[""]
    assert np.allclose(active, passive, rtol=1e-9)


def test_reduced_controller_keeps_its_promise(baseline):
    """RPB H2 (52 states) truncated to the lowest order within 1 % of the H2 cost; the cost
    and stability recomputed from the reduced SI controller."""
    P = DesignProblem(baseline, "rpb", speed="100 mph")
    d = h2(P)
    r = reduce_order(d, tol=0.01)
    assert r.controller.nstates < d.controller.nstates
    red = r.info["reduction"]
    assert red["h2_reduced"] <= 1.01 * red["h2_full"]
    K = r.controller
    A, B, C, D = closed_loop(P.blocks(), *(np.asarray(x, float) for x in (K.A, K.B, K.C, K.D)))
    from controllers.design.check import balanced
    assert h2_lyapunov(*balanced(A, B, C), D) == pytest.approx(red["h2_reduced"], rel=1e-9)
    assert h2_frequency(*balanced(A, B, C)) == pytest.approx(red["h2_reduced"], rel=1e-5)


def test_bad_design_input_is_named(baseline, lmo100):
    with pytest.raises(ModelError, match=r"the effort weight of T_bc is 0"):
        h2(DesignProblem(baseline, "lmo", weights={"effort_T": 0.0}))
    with pytest.raises(ModelError, match=r"Q: expected a 16×16 matrix over the design states"):
        lqr(lmo100, Q=np.eye(3))
    with pytest.raises(ModelError, match=r"R must be symmetric positive definite"):
        lqr(lmo100, Q=np.zeros((16, 16)), R=-np.eye(1))
    with pytest.raises(ModelError, match=r"loop_shaping: crossover_hz = -1: expected a finite number in \(0, inf\) Hz"):
        loop_shaping(lmo100, crossover_hz=-1)
    with pytest.raises(ModelError, match=r"sensor 'omega_x': not a bogie measurement"):
        loop_shaping(lmo100, sensor="omega_x")
    with pytest.raises(ModelError, match=r"sensor = 'dphi_rel1': give the sensor kind without a truck suffix"):
        loop_shaping(lmo100, sensor="dphi_rel1")          # was silently taken as 'dphi_rel'
    with pytest.raises(ModelError, match=r"sensor 'dphi_rel' is not among the problem's sensors \['a_c'\]"):
        loop_shaping(DesignProblem(baseline, "lmo", sensors=["a_c"]))
    with pytest.raises(ModelError, match=r"sensors = 'dphi_rel': expected a list of names"):
        DesignProblem(baseline, "lmo", sensors="dphi_rel")
    with pytest.raises(ModelError, match=r"gamma_tol = 0: expected a finite number in \(0, 1\)"):
        hinf(lmo100, gamma_tol=0)
    with pytest.raises(ModelError, match=r"ltr = 1e\+30: expected the recovery gain q in \(0, 1e6\]"):
        lqg(lmo100, ltr=1e30)
    with pytest.raises(ModelError, match=r"problem = NoneType: expected a controllers.DesignProblem"):
        h2(None)
    with pytest.raises(ModelError, match=r"reduce_order: expected a Design"):
        reduce_order(loop_shaping(lmo100).controller)
    with pytest.raises(ModelError, match=r"time_limit_s = -1: expected a finite number in \(0, 86400\] s"):
        h2(lmo100, time_limit_s=-1)


def test_h2_equals_lqg_with_accelerometers_feeding_through(baseline):
    """On the RPB the carbody accelerometers see the yaw torques directly (D22 ≠ 0): LQG
    handles it in the observer, H2 by the loop transformation K₀(I + D22 K₀)⁻¹ — two
    independent treatments, the same optimum (1e-7)."""
    P = DesignProblem(baseline, "rpb", speed="150 mph")
    assert np.abs(P.blocks()[8]).max() > 0
    a, b = h2(P).info["h2_norm"]["lyapunov"], lqg(P).info["h2_norm"]["lyapunov"]
    assert a == pytest.approx(b, rel=1e-7)
