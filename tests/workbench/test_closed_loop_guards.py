"""Guards of the closed-loop core (workbench.closedloop, controllers.scheduled/protocol/io,
the scorecard's stability verdict and description, scheduled steady curving), issue 20's
fresh mutation run: each test checks an independent number — the schedule's affine rule
typed here, eigenvalues and equilibria of a model closed by hand at that speed, a reload of
the saved vertex files — so a swapped end, a wrong clamp, a cached or stale parameter set
or a lost meta entry fails it."""
import control as ct
import numpy as np
import pytest

import controllers
import workbench
from controllers import ScheduledController, gains_controller, relative_steering
from controllers.io import load_controller, save_controller, vertex_paths
from controllers.protocol import FixedController, controller
from plants import ModelError
from plants.realization import system_matrix
from workbench.analysis.metrics import BY_KEY
from workbench.analysis.scorecard import stability_over_range
from workbench.closedloop import closed_loop

V_LO, V_HI = 20.0, 80.0                    # the schedule's speeds (m/s)


def _vertex(a, c, d, k):
    return ct.ss([[a]], [[-a]], [[c * k]], [[d * k]], inputs=["dy_rel"], outputs=["T_bc"], name="s")


@pytest.fixture(scope="module")
def sched(baseline):
    """A one-state law on dy_rel whose vertices differ in every matrix; vertices given
    high speed first, so nothing depends on their order."""
    k = controllers.steering_scale(baseline)
    K_hi = _vertex(-80.0, -0.2, 0.05, k)                 # at θ₁ = 1/V_HI
    K_lo = _vertex(-150.0, -0.6, 0.25, k)                # at θ₂ = 1/V_LO
    return ScheduledController([(1 / V_HI, K_hi), (1 / V_LO, K_lo)], name="s"), K_hi, K_lo


def _rule(K_hi, K_lo, V):
    """K(V) by the rule of the saved files, typed here: K₁ + (θ − θ₁)/(θ₂ − θ₁)(K₂ − K₁)."""
    th = min(max(1 / V, 1 / V_HI), 1 / V_LO)             # the scheduling variable saturates
    x = (th - 1 / V_HI) / (1 / V_LO - 1 / V_HI)
    return [np.asarray(getattr(K_hi, m), float) + x * (np.asarray(getattr(K_lo, m), float)
                                                        - np.asarray(getattr(K_hi, m), float)) for m in "ABCD"]


def _by_hand(fam, K_hi, K_lo, V):
    A, B, C, D = _rule(K_hi, K_lo, V)
    K = ct.ss(A, B, C, D, inputs=["dy_rel"], outputs=["T_bc"], states=list(K_hi.state_labels), name="s")
    return workbench.as_model(dict(fam, controller=K))


SPEEDS = [10.0, V_LO, 27.0, 45.0, V_HI, 120.0]             # below, at, inside, at, above the schedule


@pytest.mark.parametrize("V", SPEEDS)
def test_scheduled_matrices_follow_the_affine_rule_and_clamp(sched, V):
    S, K_hi, K_lo = sched
    for got, want in zip(S.matrices(V), _rule(K_hi, K_lo, V)):
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=0)


def test_below_the_schedule_is_the_low_speed_vertex_and_above_the_high(sched):
    S, K_hi, K_lo = sched
    assert np.asarray(S.matrices(5.0)[3]) == pytest.approx(np.asarray(K_lo.D), rel=1e-12)
    assert np.asarray(S.matrices(500.0)[3]) == pytest.approx(np.asarray(K_hi.D), rel=1e-12)


def test_batched_matrices_are_those_of_the_loop_closed_by_hand(baseline, sched):
    """system_matrices (affine between the closed vertices, clamped outside) equals, speed
    by speed, A of the vehicle closed by hand around K(V) of the typed rule; and so do the
    eigenvalues."""
    S, K_hi, K_lo = sched
    fam = dict(params=baseline, carbody="lmo")
    loop = closed_loop(fam, S)
    got = loop.system_matrices(SPEEDS)
    for A, V in zip(got, SPEEDS):
        want = system_matrix(_by_hand(fam, K_hi, K_lo, V), V)
        scale = np.abs(want).max()
        assert np.abs(A - want).max() <= 1e-9 * scale, V
        ev, ev_want = np.sort_complex(np.linalg.eigvals(A)), np.sort_complex(np.linalg.eigvals(want))
        np.testing.assert_allclose(ev, ev_want, rtol=1e-7, atol=1e-9)


def test_scheduled_loop_on_an_acceleration_sensor_is_refused_by_the_batched_matrices(baseline):
    """ε₃ feeds da_rel: the closed loop is not affine in 1/V, so an interpolation would be
    wrong — it must be refused, not returned."""
    K1 = gains_controller(relative_steering(baseline, (1, 1, 0.5)), "lmo", name="k")
    K2 = gains_controller(relative_steering(baseline, (2, 0.5, 1)), "lmo", name="k")
    loop = closed_loop(dict(params=baseline), ScheduledController([(1 / 150, K1), (1 / 20, K2)]))
    with pytest.raises(ModelError, match="not affine in 1/V"):
        loop.system_matrices([60.0])


def test_exact_matrices_with_params_are_the_changed_vehicle_closed_by_hand(baseline, sched):
    S, K_hi, K_lo = sched
    fam = dict(params=baseline, carbody="lmo")
    ch = {"f": 0.6 * baseline.f, "alpha": 0.07}
    loop = closed_loop(fam, S)
    for V in (30.0, 60.0):
        got = loop.exact_matrices([V], ch)[0]
        want = system_matrix(_by_hand(dict(fam, params=baseline.replace(**ch)), K_hi, K_lo, V), V)
        assert np.abs(got - want).max() <= 1e-12 * np.abs(want).max()
    # and for a fixed controller (one batched call, the cached nominal model must not answer)
    fixed = closed_loop(fam, S(45.0))
    nominal = fixed.exact_matrices([45.0])[0]
    changed = fixed.exact_matrices([45.0], ch)[0]
    want = system_matrix(workbench.as_model(dict(fam, params=baseline.replace(**ch), controller=S(45.0))), 45.0)
    assert np.abs(changed - want).max() <= 1e-12 * np.abs(want).max()
    assert np.abs(changed - nominal).max() > 1e-3 * np.abs(nominal).max()


def test_model_with_params_after_the_nominal_one_is_the_changed_vehicle(baseline):
    """A fixed loop's nominal model is cached; a model asked with params afterwards is the
    changed vehicle's (its creep coefficient), not the cached one."""
    loop = closed_loop(dict(params=baseline, carbody="lmo"), gains_controller(
        relative_steering(baseline, (1, 1, 0)), "lmo", name="k"))
    assert loop.model().params.f == baseline.f
    assert loop.model(params={"f": 0.5 * baseline.f}).params.f == 0.5 * baseline.f
    assert loop.model().params.f == baseline.f


def test_with_params_is_the_vehicle_with_those_params_and_the_law_frozen(baseline):
    """with_params changes the vehicle; a relative-steering law given as ε keeps its gains
    of the nominal vehicle (hardware): the gains are relative_steering at the nominal f, not
    at the new one."""
    eps = (1.0, 1.0, 0.0)
    loop = closed_loop(dict(params=baseline, carbody="rpb", eps=eps))
    new = loop.with_params({"f": 0.5 * baseline.f, "alpha": 0.06})
    assert new.family["params"].f == 0.5 * baseline.f and new.family["params"].alpha == 0.06
    m = new.model()
    assert m.params.f == 0.5 * baseline.f
    nominal = relative_steering(baseline, eps).vector
    retuned = relative_steering(baseline.replace(f=0.5 * baseline.f), eps).vector
    assert not np.allclose(nominal, retuned)                 # the test can tell them apart
    want = workbench.as_model(dict(params=baseline.replace(f=0.5 * baseline.f, alpha=0.06), carbody="rpb",
                                   gains=relative_steering(baseline, eps)))
    for V in (20.0, 60.0):
        assert np.abs(system_matrix(m, V) - system_matrix(want, V)).max() <= 1e-12 * np.abs(system_matrix(want, V)).max()
    # the same through model(params=...) of the original loop
    m2 = loop.model(params={"f": 0.5 * baseline.f, "alpha": 0.06})
    assert np.abs(system_matrix(m2, 60.0) - system_matrix(want, 60.0)).max() <= 1e-12 * np.abs(system_matrix(want, 60.0)).max()


def test_meta_given_overrides_and_a_loaded_method_is_kept(tmp_path, baseline, sched):
    S = sched[0]
    assert controller(S, meta={"method": "lpv"}).meta["method"] == "lpv"
    assert S.with_meta({"method": "lpv", "speed_m_s": [1.0]}).meta["method"] == "lpv"
    assert S.with_meta({"method": "lpv"}).meta["schedule"] == "affine in 1/V"
    F = FixedController(S(40.0), {"method": "fixed", "carbody": "lmo"})
    g = controller(F, meta={"method": "hinf"})
    assert g.meta == {"method": "hinf", "carbody": "lmo"}
    K = load_controller(save_controller(tmp_path / "k.npz", S(40.0), method="hinf"))
    assert controller(K).meta["method"] == "hinf"


@pytest.mark.parametrize("ext", [".npz", ".mat"])
def test_saved_schedule_reloads_to_the_same_law(tmp_path, sched, ext):
    """vertex1 is the low speed (θ = 1/V_lo), vertex2 the high; a schedule rebuilt from the
    two files' own theta gives the typed rule's matrices at every speed."""
    S, K_hi, K_lo = sched
    paths = save_controller(tmp_path / f"law{ext}", S, method="scheduled")
    assert [str(p) for p in paths] == [str(p) for p in vertex_paths(tmp_path / f"law{ext}")]
    v1, v2 = (load_controller(p) for p in paths)
    assert v1.meta["theta"][0] == pytest.approx(1 / V_LO, rel=1e-12)
    assert v2.meta["theta"][0] == pytest.approx(1 / V_HI, rel=1e-12)
    np.testing.assert_allclose(np.asarray(v1.D), np.asarray(K_lo.D), rtol=1e-12)
    np.testing.assert_allclose(np.asarray(v2.D), np.asarray(K_hi.D), rtol=1e-12)
    assert sorted(v1.meta["speed_m_s"]) == pytest.approx([V_LO, V_HI], rel=1e-12)
    R = ScheduledController([(K.meta["theta"][0], K) for K in (v1, v2)])
    for V in SPEEDS:
        for got, want in zip(R.matrices(V), _rule(K_hi, K_lo, V)):
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=0)


def test_margin_metrics_read_the_worst_loop_and_prefer_more(baseline):
    """A margin is better when larger (a larger phase margin, disk α or gain margin is more
    robust); its row value is the worst (least) loop's; the response metrics prefer less."""
    for key in ("pm_abs_deg", "loop_disk_alpha", "gm_upper_db", "gm_lower_db", "multiloop_disk_alpha"):
        assert BY_KEY[key].best([0.3, 0.6]) == 0.6 and BY_KEY[key].beats(0.6, 0.3), key
    for key in ("rms_g", "iso_awd_m_s2", "rms_te_in", "asd_peak_g2_per_hz", "sperling_wz", "curving_in_ft"):
        assert BY_KEY[key].best([0.3, 0.6]) == 0.3 and BY_KEY[key].beats(0.3, 0.6), key

    class Row:
        margins = {a: {"closed_loop_stable": True, "phase_margin_deg": pm, "disk_alpha": da,
                       "gain_margin_upper": 10.0, "gain_margin_lower": 0.1}
                   for a, pm, da in (("T_bc", -30.0, 0.4), ("T_bc2", 60.0, 0.9))}
    assert BY_KEY["pm_abs_deg"].read(Row) == 30.0
    assert BY_KEY["loop_disk_alpha"].read(Row) == 0.4


def test_unstable_over_the_whole_range_is_not_stable_over_it(baseline):
    """The passive RC LMO beyond its critical speed (≈ 89 m/s) is unstable at every grid
    speed of 100–120 m/s: no crossing in the range, and still not stable over it."""
    fam = dict(params=baseline, carbody="lmo")
    V = np.linspace(100.0, 120.0, 5)
    assert np.linalg.eigvals(system_matrix(workbench.as_model(fam), V)).real.max(axis=-1).min() > 0
    st = stability_over_range(fam, (100.0, 120.0), n_grid=5)
    assert st["crossings"] == [] and not st["stable_at_start"]
    assert st["stable_over_range"] is False


def test_scheduled_curving_over_several_speeds_is_each_speeds_own(baseline, sched):
    """steady_curving of a scheduled loop at [30, 60] m/s: each entry is the equilibrium
    K q = F of the vehicle closed by hand around K(V) of the typed rule at that speed."""
    S, K_hi, K_lo = sched
    fam = dict(params=baseline, carbody="lmo")
    got = workbench.steady_curving(closed_loop(fam, S), [30.0, 60.0]).yR[""]
    for i, V in enumerate((30.0, 60.0)):
        want = workbench.steady_curving(_by_hand(fam, K_hi, K_lo, V), [V]).yR[""][0]
        assert got[i] == pytest.approx(want, rel=1e-9)


def test_scorecard_describes_the_schedule_low_to_high(baseline, sched):
    S = sched[0]
    sc = workbench.score(dict(params=baseline, carbody="lmo"), S, speeds=[40.0], speed_range=(20, 80),
                         n_grid=5, margins=False)
    sch = sc.description["controller"]["schedule"]
    assert sch["speed_range_m_s"] == pytest.approx([V_LO, V_HI], rel=1e-12)
    assert sch["rule"] == "affine in 1/V"


def test_passive_lmo_loses_stability_once_between_60_and_120_m_s(baseline):
    """Stable at 60 m/s and unstable at 120 m/s (eigenvalues here): the one crossing in
    between is where stability is lost, and the loop is unstable just above it."""
    fam = dict(params=baseline, carbody="lmo")
    a = np.linalg.eigvals(system_matrix(workbench.as_model(fam), [60.0, 120.0])).real.max(axis=-1)
    assert a[0] < 0 < a[1]
    st = stability_over_range(fam, (60.0, 120.0), n_grid=7)
    (c,) = st["crossings"]
    assert c["direction"] == "loses"
    above = np.linalg.eigvals(system_matrix(workbench.as_model(fam), [c["speed_m_s"] + 0.5])).real.max()
    assert above > 0


def test_robustness_samples_are_the_vehicles_they_name(baseline):
    """Each sample's spectral abscissa is that of the vehicle with the sample's parameters,
    assembled here; the samples lie in the box asked for."""
    from workbench.certificates.robustness import robustness
    K = gains_controller(relative_steering(baseline, (1, 1, 0)), "lmo", name="k")
    box = {"f": (0.5 * baseline.f, 0.9 * baseline.f), "alpha": (0.02, 0.04)}
    r = robustness(dict(params=baseline, carbody="lmo"), K, speeds=[60.0], spread=box, n_samples=8, seed=3)
    for k, (lo, hi) in box.items():
        assert lo <= r.samples[k].min() and r.samples[k].max() <= hi
    for i in (0, 5):
        m = workbench.as_model(dict(params=baseline.replace(**r.sample(i)), carbody="lmo", controller=K))
        assert abs(np.linalg.eigvals(system_matrix(m, 60.0)).real.max() - r.max_real_1_s[0, i]) < 1e-9
