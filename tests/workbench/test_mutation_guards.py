"""Guards for points of this session's changes that a fresh mutation run (issue 20) found
unguarded: each test fails on one single-point mutation and checks an independent number
(a hand-built equilibrium, an independent eigenvalue grid, a direct-solve crossover, a
hand-made schedule) rather than the code's own output.  Each runs in about a second."""
import math
from types import SimpleNamespace

import control as ct
import numpy as np
import pytest

import plants
import workbench
from gfm_tables import tables
from plants.realization import system_matrix
from conftest import FT, MPH


# -- plants/assembly.py: the point accelerometers' curve reading ------------------------------
def test_point_accelerometer_law_reads_the_inward_centripetal_acceleration(baseline):
    """A static law T_bc1 = k·a_c1 on the RC-RPB.  The carbody follows the track, so every
    point of it accelerates inward at −V²/R (a rigid body turning at −V/R: the lateral
    acceleration of any point on its axis is V·ψ̇, the same at the ends as at the centre);
    in steady state the law applies k·(−V²/R).  The equilibrium K q = F_curve + g_T1·k·(−V²)
    (R = 1) is built by hand from the passive model's curving loads and must equal
    ``steady_curving`` to 1e-9 for both trucks; the law's effect is ≥ 5 % of passive, so a
    flipped sign (a_c1 reading +V²/R) cannot hide."""
    from workbench.analysis.curving import curving_loads
    k = 2e4
    K = ct.ss([], [], [], [[k]], inputs=["a_c1"], outputs=["T_bc1"], name="law")
    fam = dict(params=baseline, carbody="rpb", truck="rc")
    V = np.array([20.0, 40.0])
    got = workbench.steady_curving(fam | {"controller": K}, V).yR
    passive = workbench.steady_curving(fam, V).yR
    model = workbench.as_model(fam)
    g = model.G[:, model.actuators.index("T_bc1")]
    q = [np.linalg.solve(model.K, curving_loads(model, v, 1.0) + g * k * (-v**2)) for v in V]
    for s in ("1", "2"):
        want = np.array([x[model.dofs.index(f"y_b{s}")] for x in q])
        assert np.allclose(got[s], want, rtol=1e-9, atol=0), s
    assert np.all(np.abs(got["1"] - passive["1"]) > 0.05 * np.abs(passive["1"]))


# -- workbench/compare.py: the worst truck of the curving factor ------------------------------
def test_curving_factor_is_the_worst_truck_over_the_worst_passive_truck(baseline):
    """RC-RPB at 100 mph: the trucks curve very differently (passive |y_b·R| 32.8 vs 4.6 m²),
    so the factor of ε = (1, 0, 0) is max over the trucks of its own steady curving over the
    passive max, computed here by ``steady_curving`` directly (rel 1e-9), not min/min."""
    from workbench import compare
    fam = dict(params=baseline, carbody="rpb", truck="rc")
    law = fam | {"eps": (1.0, 0.0, 0.0)}
    V = np.array([100 * MPH])
    c = compare([workbench.score(fam, speeds=["100 mph"], margins=False, name="passive"),
                 workbench.score(law, speeds=["100 mph"], margins=False, name="steer")])
    mine = workbench.steady_curving(law, V).yR
    ref = workbench.steady_curving(fam, V).yR
    worst = lambda y: max(abs(float(v[0])) for v in y.values())
    least = lambda y: min(abs(float(v[0])) for v in y.values())
    assert least(ref) < 0.5 * worst(ref)                       # the trucks differ: min ≠ max matters
    assert c.curving_factor[0]["steer"] == pytest.approx(worst(mine) / worst(ref), rel=1e-9)
    assert c.curving_factor[0]["passive"] == pytest.approx(1.0, rel=1e-12)
    assert "steer" in c.unusable(0)                            # 2.1 × passive (thesis Fig. 10-8)


# -- workbench/report/render.py: the margin table's two crossover columns ---------------------
def _direct(L, w):
    A, B, C, D = (np.asarray(x, float) for x in (L.A, L.B, L.C, L.D))
    n = A.shape[0]
    return np.array([(C @ np.linalg.solve(1j * x * np.eye(n) - A, B))[0, 0] + D[0, 0] for x in np.atleast_1d(w)])


def _crossovers(L):
    """Gain crossovers |L(jω)| = 1 by a direct solve on a log grid, bisected."""
    w = np.logspace(-3, 4, 20_000)
    g = np.abs(_direct(L, w)) - 1
    out = []
    for i in np.flatnonzero(np.sign(g[1:]) != np.sign(g[:-1])):
        a, b = w[i], w[i + 1]
        for _ in range(60):
            c = np.sqrt(a * b)
            a, b = (c, b) if np.sign(abs(_direct(L, c)[0]) - 1) == np.sign(g[i]) else (a, c)
        out.append(float(np.sqrt(a * b)))
    return out


def test_margin_table_puts_each_crossover_under_its_own_column(baseline):
    """RC-RPB ε = (1, 0, 0), loop T_bc2 at 100 mph: its PM is a lead and its delay margin is
    set at another crossover.  In the report's margin table, the ω_PM cell is the crossover
    where angle(−L) is smallest in size (and PM [deg] that angle), the ω_DM cell the one with
    the least lag/ω (lag in [0°, 360°)), and the delay margin that lag/ω — each crossover
    found here by a direct solve."""
    from plants.numerics.stability_margins import siso_margins
    from workbench.analysis.margins import broken_loop
    from workbench.app.report.render import _margins_md
    V = 100 * MPH
    L, _ = broken_loop(dict(params=baseline, carbody="rpb", truck="rc", eps=(1.0, 0.0, 0.0)), V, "T_bc2")
    m = siso_margins(L, actuator="T_bc2", speed_m_s=V).to_dict()
    xs = _crossovers(L)
    pm = {x: float(np.angle(-_direct(L, x)[0])) for x in xs}                   # L·e^{−j·PM} = −1
    w_pm = min(xs, key=lambda x: abs(pm[x]))
    tau = {x: (pm[x] % (2 * np.pi)) / x for x in xs}
    w_dm = min(xs, key=lambda x: tau[x])
    assert abs(w_pm - w_dm) > 0.2 * w_pm                                        # the swap would show
    t = tables("\n".join(_margins_md({"speeds": [{"speed_m_s": V, "margins": {"T_bc2": m}}]}, {})))[0]
    row = dict(zip(t.header, t.rows[0]))
    assert float(row["ω_PM [rad/s]"]) == pytest.approx(w_pm, rel=1e-3)
    assert float(row["ω_DM [rad/s]"]) == pytest.approx(w_dm, rel=1e-3)
    assert float(row["PM [deg]"]) == pytest.approx(math.degrees(pm[w_pm]), rel=1e-3)
    assert float(row["PM [deg]"]) < 0                                           # a lead
    assert float(row["delay margin [s]"]) == pytest.approx(tau[w_dm], rel=1e-3)


# -- workbench/report/render.py and plotting.py: curving drawn only where stable --------------
def _stable_grid(fam, V):
    """Stable at each speed: max Re λ of the first-order system matrix ≤ 1e-9 (eigvals)."""
    return np.linalg.eigvals(system_matrix(workbench.as_model(fam), V)).real.max(axis=-1) <= 1e-9


def test_report_curving_figure_is_drawn_where_an_eigenvalue_grid_says_stable(baseline):
    """RC-LMO ε1 = 1 loses stability near 286 ft/s.  The report's curving figure over
    0.5 m/s … 600 ft/s draws the design's curve exactly where the closed loop's eigenvalues
    are in the left half plane (an independent eigvals grid at the figure's 60 speeds), with
    the passive vehicle drawn everywhere as the reference."""
    from workbench.app.report.render import _curving_figure
    fam = dict(params=baseline, carbody="lmo", truck="rc", yaw_secondary="parallel", eps=(1.0, 0.0, 0.0))
    design = SimpleNamespace(name="steer", family=fam, synthesis=None)
    study = SimpleNamespace(speed_range=(0.5, 600 * FT))
    fig = _curving_figure(design, workbench.as_model(fam), study)
    ax = fig.axes[0]
    ok = _stable_grid(fam, np.linspace(0.5, 600 * FT, 60))
    assert ok[0] and not ok[-1]
    y = np.asarray(next(ln for ln in ax.lines if ln.get_label() == "steer").get_ydata(), float)
    assert np.array_equal(np.isfinite(y), ok)
    ref = np.asarray(next(ln for ln in ax.lines if ln.get_label().startswith("passive")).get_ydata(), float)
    assert np.all(np.isfinite(ref))


def test_curving_figure_names_the_first_unstable_speed(baseline):
    """The 'unstable from … ft/s' legend entry and its vertical line are at the first grid
    speed where the eigenvalue grid says unstable (not the last stable one)."""
    from workbench import steady_curving
    from workbench.app import plotting
    fam = dict(params=baseline, carbody="lmo", truck="rc", eps=(1.0, 0.0, 0.0))
    V = np.linspace(0.5, 600 * FT, 40)
    ok = _stable_grid(fam, V)
    first = V[np.flatnonzero(~ok)[0]] / FT
    assert V[np.flatnonzero(~ok)[0] - 1] / FT < first - 5                    # grid steps are visible
    ax = plotting.plot_curving({"s": steady_curving(fam, V)}, stable={"s": ok}).axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert f"s: unstable from {first:.0f} ft/s (no steady state)" in labels
    vlines = [ln for ln in ax.lines if ln.get_linestyle() == "-." and len(ln.get_xdata()) == 2]
    assert any(np.allclose(ln.get_xdata(), first, rtol=1e-12) for ln in vlines)


# -- workbench/report/saved.py: which vertex file is which ------------------------------------
def test_report_saves_vertex1_at_the_low_speed(tmp_path, baseline):
    """A hand-made schedule over 20–200 ft/s whose two vertices differ (D = 1 at the low
    speed, D = 3 at the high): controller_files writes vertex1 with θ = 1/V_low and the
    low-speed matrices, vertex2 with θ = 1/V_high and the high-speed ones."""
    from controllers.design import SCHEDULE_RULE
    from controllers.scheduled import ScheduledController
    from controllers.io import load_controller
    from workbench.app.report.saved import controller_files
    lo, hi = 20 * FT, 200 * FT
    mk = lambda d: ct.ss([[-1.0]], [[1.0]], [[d]], [[d]], inputs=["dphi_rel"], outputs=["T_bc"], name="k")
    S = ScheduledController([(1 / hi, mk(3.0)), (1 / lo, mk(1.0))], name="k")
    design = SimpleNamespace(name="sched", bound=False, controller={"type": "scheduled"},
                             family=dict(params=baseline, carbody="lmo", truck="rc", yaw_secondary="parallel"),
                             synthesis=SimpleNamespace(controller=S, method="scheduled", speed_m_s=None, info={}))
    files = controller_files(SimpleNamespace(designs=[design]), tmp_path)
    assert files == {"sched": [f"controllers/whole-range-scheduled-lmo-vertex{k}.mat" for k in (1, 2)]}
    K1, K2 = (load_controller(tmp_path / f) for f in files["sched"])
    assert K1.meta["theta"][0] == pytest.approx(1 / lo, rel=1e-12)
    assert K2.meta["theta"][0] == pytest.approx(1 / hi, rel=1e-12)
    assert float(np.asarray(K1.D)[0, 0]) == 1.0 and float(np.asarray(K2.D)[0, 0]) == 3.0
    assert K1.meta["schedule"] == SCHEDULE_RULE


# -- controllers/design/fixed.py: design speeds within the tuning range -----------------------
def test_fixed_law_refuses_design_speeds_outside_its_speed_range_before_tuning(baseline, monkeypatch):
    """fixed_structured(speed_range = 50–100 ft/s, design_speeds = [200 mph = 293 ft/s]) is
    refused naming the speed, before the tuner is built (a sentinel tuner fails the test)."""
    import importlib
    fixed = importlib.import_module("controllers.design.fixed")

    def sentinel(*a, **k):
        raise AssertionError("the law was tuned with a design speed outside speed_range")
    monkeypatch.setattr(fixed, "_Tuner", sentinel)
    with pytest.raises(plants.ModelError, match=r"design_speeds\[0\] = 89\.41 m/s: outside speed_range "
                                                 r"15\.24–30\.48 m/s"):
        fixed.fixed_structured(baseline, "lmo", speed_range=("50 ft/s", "100 ft/s"), design_speeds=["200 mph"])
