"""Whole-range designs on the RC-LMO baseline, checked by independent paths: the fixed
structured law is stable on a dense eigenvalue grid 1–600 ft/s, certified by the vertex
LMIs over 10–600 ft/s, leaves steady curving exactly the passive vehicle's, and reloads
from its .mat to the same scorecard; the scheduled LPV controller follows the affine-in-1/V
rule of its saved vertices, its synthesis Lyapunov matrix re-checks on the vehicle model,
and its closed loop is stable on a dense grid over its range."""
import numpy as np
import pytest

import workbench
from controllers.design import SCHEDULE_RULE, fixed_structured, scheduled
from controllers.io import load_controller
from plants.realization import system_matrix
from plants.units import FT
from workbench.certificates.synthesis import synthesis_certificate
from workbench.closedloop import closed_loop


# fixed_lmo: fixed_structured(baseline, "lmo"), the session fixture of tests/conftest.py


SCHED = dict(speed_range=("20 ft/s", "600 ft/s"), gamma_tol=0.5)


@pytest.fixture(scope="module")
def sched_run(baseline):
    """The LMO scheduled synthesis, and the LMI solution its γ search found (recorded, so a
    test that needs the same solution for another output trim need not search again)."""
    import importlib
    lpv = importlib.import_module("controllers.design.lpv_synthesis")
    real, found = lpv._gamma_search, []

    def record(problem):
        found.append((problem, real(problem)))
        return found[-1][1]

    lpv._gamma_search = record
    try:
        design = scheduled(baseline, "lmo", **SCHED)
    finally:
        lpv._gamma_search = real
    return design, found[0]


@pytest.fixture(scope="module")
def sched_lmo(sched_run):
    return sched_run[0]


def test_fixed_law_is_stable_and_certified_over_the_range(baseline, fixed_lmo):
    fam = dict(params=baseline, carbody="lmo", controller=fixed_lmo)
    V = np.linspace(1 * FT, 600 * FT, 3000)
    a = np.linalg.eigvals(system_matrix(workbench.as_model(fam), V)).real.max(axis=-1)
    assert a.max() < 0                                    # dense grid, independent of the LMI
    assert fixed_lmo.info["least_damping_grid"] >= 0.05
    cert = workbench.certify(fam, speed_range=("10 ft/s", "600 ft/s"))
    assert cert.certified and cert.min_margin >= cert.threshold
    assert all(t["met"] for t in fixed_lmo.info["targets"].values())


def test_fixed_law_keeps_the_passive_curving(baseline, fixed_lmo):
    """Wash-out: zero static gain, so the steady-curving equilibrium is the passive one."""
    V = [10.0, 40.0, 80.0]
    a = workbench.steady_curving(dict(params=baseline, carbody="lmo"), V).yR[""]
    b = workbench.steady_curving(dict(params=baseline, carbody="lmo", controller=fixed_lmo), V).yR[""]
    assert np.allclose(a, b, rtol=1e-9)


def test_fixed_law_mat_reloads_to_the_same_scorecard(tmp_path, baseline, fixed_lmo):
    K = load_controller(fixed_lmo.save(tmp_path / "whole-range-fixed-lmo.mat"))
    fam = dict(params=baseline, carbody="lmo")
    a = workbench.score(fam, fixed_lmo, speeds=["150 mph"], speed_range=("1 ft/s", "600 ft/s"))
    b = workbench.score(fam, K, speeds=["150 mph"], speed_range=("1 ft/s", "600 ft/s"))
    assert a.to_dict()["rows"] == b.to_dict()["rows"] and a.stability == b.stability


def test_scheduled_controller_follows_its_vertices(tmp_path, sched_lmo):
    """K(V) = K₁ + (θ − θ₁)/(θ₂ − θ₁)·(K₂ − K₁) with θ = 1/V, from the saved vertex files."""
    from controllers.io import save_controller
    S = sched_lmo.controller
    files = []
    for k, (theta, K) in enumerate(zip(S.theta, S.vertices)):
        files.append(save_controller(tmp_path / f"v{k}.mat", K, method="scheduled", theta=theta,
                                     schedule=SCHEDULE_RULE))
    (K1, K2) = (load_controller(f) for f in files)
    t1, t2 = K1.meta["theta"][0], K2.meta["theta"][0]
    assert K1.meta["schedule"] == "affine in 1/V"
    V = 75.0
    x = (1 / V - t1) / (t2 - t1)
    for m in "ABCD":
        want = np.asarray(getattr(K1, m)) + x * (np.asarray(getattr(K2, m)) - np.asarray(getattr(K1, m)))
        assert np.allclose(np.asarray(getattr(S(V), m)), want, rtol=1e-12, atol=0)


def test_scheduled_design_save_writes_its_vehicle_and_vertices(tmp_path, sched_lmo):
    """Design.save: vertex1 is the low speed (θ = 1/V_lo), each file names its vehicle."""
    files = sched_lmo.save(tmp_path / "s.mat")
    K1, K2 = (load_controller(f) for f in files)
    lo, hi = sched_lmo.controller.speed_range_m_s
    assert K1.meta["theta"][0] == pytest.approx(1 / lo, rel=1e-15) and K2.meta["theta"][0] == pytest.approx(1 / hi)
    for K in (K1, K2):
        assert (K.meta["carbody"], K.meta["truck"], K.meta["yaw_secondary"]) == ("lmo", "rc", "parallel")


def test_trimmed_scheduled_controller_is_the_synthesised_one_scaled_and_certified_anew(baseline, sched_run,
                                                                                         monkeypatch):
    """trim = 0.5: the trim enters after the γ search (its problem data — every LMI input —
    are those of the untrimmed problem, checked here), so the trimmed design reuses the
    untrimmed search's LMI solution; its vertex outputs are halved (C, D × 0.5, A and B
    equal to round-off); the synthesis's Lyapunov matrix is not claimed for it, and
    workbench.certify proves it over the schedule where an independent dense grid agrees."""
    import importlib
    lpv = importlib.import_module("controllers.design.lpv_synthesis")
    sched_lmo, (problem, sol) = sched_run

    def same_search(p):
        for a, b in zip(p.scaled.lmi_args, problem.scaled.lmi_args):
            assert all(np.array_equal(x, y) for x, y in zip(np.atleast_1d(a), np.atleast_1d(b))) \
                if isinstance(a, (list, tuple)) else np.array_equal(a, b)
        return sol

    monkeypatch.setattr(lpv, "_gamma_search", same_search)
    trimmed = scheduled(baseline, "lmo", **SCHED, trim=0.5)
    for Kt, K in zip(trimmed.controller.vertices, sched_lmo.controller.vertices):
        for m, k in (("A", 1.0), ("B", 1.0), ("C", 0.5), ("D", 0.5)):
            want = k * np.asarray(getattr(K, m))
            assert np.allclose(np.asarray(getattr(Kt, m)), want, rtol=1e-9, atol=1e-12 * np.abs(want).max())
    assert trimmed.info["trim"] == 0.5 and "lyapunov" not in trimmed.info
    fam = dict(params=baseline, carbody="lmo")
    with pytest.raises(ValueError, match="trimmed"):
        synthesis_certificate(fam, trimmed)
    lo, hi = trimmed.controller.speed_range_m_s
    c = workbench.certify(fam, trimmed.controller, (lo, hi))
    V = np.linspace(lo, hi, 500)
    assert c.certified and np.linalg.eigvals(closed_loop(fam, trimmed).system_matrices(V)).real.max() < 0
    with pytest.raises(ValueError, match=r"trim = 1.5"):
        scheduled(baseline, "lmo", trim=1.5)


def test_scheduled_closed_loop_is_certified_and_stable(baseline, sched_lmo):
    fam = dict(params=baseline, carbody="lmo")
    own = synthesis_certificate(fam, sched_lmo)
    assert own["certified"] and min(own["margins"].values()) > 1e-9
    lo, hi = sched_lmo.controller.speed_range_m_s
    V = np.linspace(lo, hi, 400)
    loop = closed_loop(fam, sched_lmo)
    direct = np.array([np.linalg.eigvals(system_matrix(loop.model(v), v)).real.max() for v in V[::40]])
    batched = np.linalg.eigvals(loop.system_matrices(V[::40])).real.max(axis=-1)
    assert np.allclose(direct, batched, rtol=1e-8, atol=1e-10)        # affine interpolation = closure
    exact = np.linalg.eigvals(loop.exact_matrices(V[::40])).real.max(axis=-1)
    assert np.allclose(exact, direct, rtol=0, atol=0)                  # one closure per speed, the same
    assert np.linalg.eigvals(loop.system_matrices(V)).real.max() < 0
    assert max(sched_lmo.info["lmi_recheck_vertex_max_eig_relative"]) < 0


def test_scheduled_curving_is_the_passive_one(baseline, sched_lmo):
    fam = dict(params=baseline, carbody="lmo")
    loop = closed_loop(fam, sched_lmo)
    for v in (10.0, 60.0):
        a = workbench.steady_curving(fam, [v]).yR[""]
        b = workbench.steady_curving(loop.model(v), [v]).yR[""]
        assert np.allclose(a, b, rtol=1e-9)


def test_whole_range_options_are_checked_before_any_synthesis(baseline):
    """Each bad option is one error naming it (they used to run the full search, or fail
    late with an unrelated message)."""
    bad = [(dict(zeta_min=1.5), r"zeta_min = 1.5: expected a finite number in \(0, 1\)"),
           (dict(lead="no"), r"lead = 'no': expected True or False"),
           (dict(rolloff_hz=-1), r"rolloff_hz = -1: expected a finite number in \(0, inf\) Hz"),
           (dict(speed_range=("600 ft/s", "20 ft/s")), r"speed_range = .*: expected 0 < low < high"),
           (dict(design_speeds="100 mph"), r"design_speeds = '100 mph': expected a non-empty list"),
           (dict(sensors=["dphi_rel1"]), r"sensor 'dphi_rel1': give the kind without a truck suffix"),
           (dict(maxiter=0), r"maxiter = 0: expected a whole number ≥ 1")]
    for kw, msg in bad:
        with pytest.raises(ValueError, match=msg):
            fixed_structured(baseline, "lmo", **kw)
    bad = [(dict(noise={"dphi_rel": -1}), r"noise.dphi_rel = -1.0: must be finite and > 0"),
           (dict(noise={"foo": 1}), r"noise: 'foo' is not one of the problem's sensors"),
           (dict(sensors=["omega_c"]), r"'omega_c' \(carbody yaw-rate gyro\) is not taken"),
           (dict(sensors=["dphi_rel", "dphi_rel"]), r"expected distinct names"),
           (dict(washout_hz=-1), r"washout_hz = -1: expected a finite number in \(0, 1\) Hz"),
           (dict(speed_range=(1, 2, 3)), r"speed_range = \(1, 2, 3\): expected \(low, high\)"),
           (dict(solver="FOO"), r"solver = 'FOO': not an installed cvxpy solver")]
    for kw, msg in bad:
        with pytest.raises(ValueError, match=msg):
            scheduled(baseline, "lmo", **kw)


def test_scheduled_scoring_checks_its_arguments(baseline, sched_lmo):
    fam = dict(params=baseline, carbody="lmo")
    with pytest.raises(ValueError, match=r"speed_range = .*: expected \(low, high\) with low < high"):
        workbench.score(fam, sched_lmo, speeds=["100 mph"], speed_range=("600 ft/s", "10 ft/s"))
    with pytest.raises(ValueError, match=r"speed_range = .*: expected \(low, high\)"):
        workbench.score(fam, sched_lmo, speeds=["100 mph"], speed_range=(1, 2, 3))
    with pytest.raises(ValueError, match=r"the family already has a 'controller'; give one or the other"):
        workbench.score(dict(fam, controller=sched_lmo), sched_lmo, speeds=["100 mph"])


def test_certifying_beyond_the_schedule_says_why_not(baseline, sched_lmo):
    """Outside its schedule the controller is held at the nearest vertex, so A(θ) is not
    affine there: no vertex certificate, and the message names the cause."""
    with pytest.raises(ValueError, match=r"the range reaches outside the schedule \(6.096–182.88 m/s\)"):
        workbench.certify(dict(params=baseline, carbody="lmo"), sched_lmo, speed_range=("10 ft/s", "600 ft/s"))
