"""The norms a design states are those of the controller it returns (and saves): the H∞
norm of a reduced H∞ controller recomputed by python-control's own LFT and L∞ norm, the
reduction's tolerance on ‖T_zw‖∞, and the final H∞ re-check refusing a wrong norm."""
import importlib

import control as ct
import numpy as np
import pytest

from controllers.design import DesignProblem, SynthesisError, hinf, reduce_order

hinf_module = importlib.import_module("controllers.design.hinf")   # the package exports a function of that name


@pytest.fixture(scope="module")
def lmo_hinf(baseline):
    problem = DesignProblem(baseline, "lmo", speed="100 mph")
    full = hinf(problem, gamma_tol=5e-2)
    return problem, full, reduce_order(full, tol=0.02)   # 16 → 14 states; H2-only would take 10 (‖T_zw‖∞ +34 %)


def _lft_norm(problem, K):
    """‖T_zw‖∞ of the generalised plant closed with K, by python-control alone
    (StateSpace.lft + linfnorm), not by the workbench's closed_loop()."""
    A, B1, B2, C1, C2, D11, D12, D21, D22 = problem.blocks()
    P = ct.ss(A, np.hstack([B1, B2]), np.vstack([C1, C2]), np.block([[D11, D12], [D21, D22]]))
    T = P.lft(ct.ss(K.A, K.B, K.C, K.D), nu=B2.shape[1], ny=C2.shape[0])
    return float(ct.linfnorm(T)[0])


def test_stated_hinf_norm_is_the_saved_controllers(lmo_hinf):
    """The design's ``hinf_norm`` (AB13DD and sweep) is the returned controller's own: equal
    to python-control's LFT norm to 1e-4 (the sweep's refinement tolerance), for the full and
    the reduced controller alike; the reduction keeps ‖T_zw‖∞ within its tolerance."""
    problem, full, red = lmo_hinf
    for d in (full, red):
        h = d.info["hinf_norm"]
        want = _lft_norm(problem, d.controller)
        assert h["slicot_ab13dd"] == pytest.approx(want, rel=1e-4)
        assert h["frequency_sweep"] == pytest.approx(want, rel=1e-4)
    r = red.info.get("reduction")
    assert r is not None                   # a lower order met both tolerances
    assert red.controller.nstates < full.controller.nstates
    assert r["hinf_reduced"] <= (1 + r["tolerance"]) * r["hinf_full"]
    assert r["hinf_full"] == pytest.approx(full.info["hinf_norm"]["slicot_ab13dd"], rel=1e-6)
    assert red.info["hinf_norm"]["slicot_ab13dd"] == pytest.approx(r["hinf_reduced"], rel=1e-6)
    facts = " ".join(red.facts())
    assert f"{red.info['hinf_norm']['slicot_ab13dd']:.6g}" in facts


def test_final_hinf_recheck_refuses_a_norm_above_gamma(baseline, monkeypatch):
    """If the recomputed ‖T_zw‖∞ of the returned controller came out at 2γ, the design
    must refuse rather than state γ (the re-check is the claim's second path)."""
    real = hinf_module.hinf_norm

    def doubled(A, B, C, D, *, sweep=True):
        out = real(A, B, C, D, sweep=sweep)
        return {k: (2 * v if k != "peak_freq_rad_s" else v) for k, v in out.items()} if sweep else out

    monkeypatch.setattr(hinf_module, "hinf_norm", doubled)
    with pytest.raises(SynthesisError, match="the H∞ re-check fails"):
        hinf(DesignProblem(baseline, "lmo", speed="100 mph"), gamma_tol=5e-2)
