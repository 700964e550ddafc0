"""The scorecard: one path for every controller.  Thesis laws scored through their gains
and as controllers agree; a static law and the same law with an extra decoupled state
agree (exact-delay solve with controller states eliminated vs without); saved and
reloaded controllers give identical scorecards; the multi-loop disk margin agrees with
python-control's (SLICOT AB13MD μ bound); the steady-curving readings of absolute
sensors are those of a hand-built equilibrium."""
import math

import control as ct
import numpy as np
import pytest

import controllers
import workbench
from controllers.io import load_controller, save_controller
from plants.realization import system_matrix
from plants.units import MPH
from workbench.analysis.scorecard import score

SPEEDS = ["100 mph", "150 mph"]


def _flat(d, pre=""):
    out = {}
    if isinstance(d, dict):
        for k, v in d.items():
            out.update(_flat(v, f"{pre}.{k}"))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            out.update(_flat(v, f"{pre}[{i}]"))
    else:
        out[pre] = d
    return out


def _agree(a, b, rtol):
    fa, fb = _flat(a.to_dict()["rows"]), _flat(b.to_dict()["rows"])
    assert fa.keys() == fb.keys()
    for k in fa:
        x, y = fa[k], fb[k]
        if isinstance(x, float) and isinstance(y, float):
            assert y == pytest.approx(x, rel=rtol, abs=1e-12 * max(1.0, abs(x))), k
        else:
            assert x == y, k


@pytest.mark.parametrize("carbody,kind", [("lmo", "eps111"), ("rpb", "eps100"), ("lmo", "asym")])
def test_thesis_laws_scored_two_ways_agree(baseline, example_vehicle, carbody, kind):
    """Gains in M, C, K (the thesis's own path) and the same law as a static controller on
    the relative sensors closed by plants.feedback: every number of the scorecard to 1e-6."""
    if kind == "asym":
        p, g = controllers.passive_asymmetric(example_vehicle, 0.25, 0.5)
    else:
        p, g = baseline, controllers.relative_steering(baseline, (1, 1, 1) if kind == "eps111" else (1, 0, 0))
    a = score(dict(params=p, carbody=carbody, gains=g), speeds=SPEEDS, speed_range=(1, 120), margins=False)
    b = score(dict(params=p, carbody=carbody), controllers.gains_controller(g, carbody), speeds=SPEEDS,
              speed_range=(1, 120), margins=False)
    _agree(a, b, 1e-6)
    assert a.stability["crossings"] == b.stability["crossings"]


def _with_spare_state(K):
    """K plus one decoupled stable state (a pole at −3 1/s, input and output zero)."""
    n, m, p = K.nstates, K.ninputs, K.noutputs
    A = np.zeros((n + 1, n + 1))
    A[:n, :n] = np.asarray(K.A).reshape(n, n)
    A[n, n] = -3.0
    B = np.vstack([np.asarray(K.B).reshape(n, m), np.zeros((1, m))])
    B[n, 0] = 1.0
    C = np.hstack([np.asarray(K.C).reshape(p, n), np.zeros((p, 1))])
    return ct.ss(A, B, C, K.D, inputs=list(K.input_labels), outputs=list(K.output_labels), name="spare")


def test_controller_states_change_nothing_they_do_not_couple(baseline):
    """The same static law with a decoupled controller state: the frequency solve now
    eliminates a controller state modally — every number agrees to 1e-9."""
    K = controllers.relative_steering_controller(baseline, (1, 1, 0), carbody="rpb")
    fam = dict(params=baseline, carbody="rpb")
    a = score(fam, K, speeds=["150 mph"], speed_range=(1, 100))
    b = score(fam, _with_spare_state(K), speeds=["150 mph"], speed_range=(1, 100))
    _agree(a, b, 1e-9)


@pytest.mark.parametrize("ext", [".mat", ".npz"])
def test_saved_controllers_reload_to_the_same_scorecard(tmp_path, baseline, ext):
    from controllers.design import DesignProblem, loop_shaping
    d = loop_shaping(DesignProblem(baseline, "lmo", speed="100 mph"))
    path = d.save(tmp_path / f"k{ext}")
    K = load_controller(path)
    assert K.meta["method"] == "loop_shaping" and K.meta["carbody"] == "lmo"
    assert K.meta["speed_m_s"] == [pytest.approx(44.704)]
    fam = dict(params=baseline, carbody="lmo")
    _agree(score(fam, d, speeds=SPEEDS), score(fam, K, speeds=SPEEDS), 0.0)


def test_controller_file_errors_name_the_file(tmp_path):
    K = ct.ss([], [], [], [[1.0, 2.0]], inputs=["dy_rel", "dv_rel"], outputs=["T_bc"], name="k")
    p = save_controller(tmp_path / "k.npz", K)
    data = dict(np.load(p))
    data["D"] = np.zeros((3, 3))
    np.savez(tmp_path / "bad.npz", **data)
    with pytest.raises(ValueError, match=r"bad.npz: D is 3×3, expected 1×2"):
        load_controller(tmp_path / "bad.npz")
    # a dynamic law stored the other way round (B as inputs × states) is refused, not reshaped
    K3 = ct.ss([[-1.0, 0], [0, -2.0]], [[1.0, 0], [0, 1.0]], [[1.0, 1.0]], [[0.0, 0.0]],
               inputs=["dy_rel", "dv_rel"], outputs=["T_bc"], name="k3")
    data = dict(np.load(save_controller(tmp_path / "k3.npz", K3)))
    data["B"] = np.zeros((2, 2))
    data["C"] = np.array([[1.0], [1.0]])
    np.savez(tmp_path / "bad3.npz", **data)
    with pytest.raises(ValueError, match=r"bad3.npz: C is 2×1, expected 1×2 \(outputs × states"):
        load_controller(tmp_path / "bad3.npz")
    data["C"], data["D"] = np.array([[1.0, 1.0]]), np.array([[0.0], [0.0]])
    np.savez(tmp_path / "bad4.npz", **data)
    with pytest.raises(ValueError, match=r"bad4.npz: D is 2×1, expected 1×2"):
        load_controller(tmp_path / "bad4.npz")
    with pytest.raises(ValueError, match=r"nope.mat: no such controller file"):
        load_controller(tmp_path / "nope.mat")
    K2 = ct.ss([], [], [], [[1.0]])
    with pytest.raises(ValueError, match=r"controller signal 'u\[0\]': name the inputs after the plant's sensors"):
        controllers.as_controller(K2)


def test_multiloop_disk_margin_agrees_with_python_control(baseline):
    """Balanced multi-loop disk margin: our D-scaling bound (closed form for two loops) and
    control.disk_margins (SLICOT AB13MD) on the same L agree to 1e-3 (its grid); ours is
    the refined peak, so it is not larger."""
    fam = dict(params=baseline, carbody="rpb", eps=(1, 0, 0))
    m = workbench.analysis.margins.multiloop_disk_margin(fam, 100 * MPH)
    L = workbench.analysis.margins.broken_loops(fam, 100 * MPH)
    dm, _, _ = ct.disk_margins(L, np.logspace(-2, 3, 3000))
    assert m.disk_alpha <= dm * (1 + 1e-9)
    assert m.disk_alpha == pytest.approx(dm, rel=1e-3)
    single = [workbench.loop_margins(fam, 100 * MPH, a).disk_alpha for a in ("T_bc1", "T_bc2")]
    assert m.disk_alpha <= min(single)                  # simultaneous changes: never more margin


@pytest.mark.parametrize("sensor, reading", [
    ("omega_b", lambda V: -V),         # gyro: dψ/dt = −V/R (per unit curvature: −V)
    ("a_c", lambda V: -V**2),          # accelerometer: centripetal −V²/R, inward
])
def test_absolute_sensor_laws_in_a_curve_read_the_physical_signs(baseline, sensor, reading):
    """Static laws T_bc = k·ω_b and T_bc = k·a_c on the LMO.  In a steady curve (y outward,
    the curve's centre on −y, track heading ψ(x) = −x/R, see plants.model.Output) a truck
    yaw-rate gyro reads the turning rate −V/R and a carbody accelerometer the specific
    force −V²/R; in steady state q̇ = q̈ = 0, so the law applies the torque k·(reading)
    and the equilibrium is K q = F_curve + g_T·k·(reading), built here by hand from the
    passive model's curving loads.  Agreement with the closure's ``steady_curving``: 1e-9
    (both are one linear solve of the same K).  The effect of the law must be visible
    (≥ 1 % of passive), so a flipped sign cannot hide."""
    from workbench.analysis.curving import curving_loads
    k = 2e5 if sensor == "omega_b" else 2e4
    K = ct.ss([], [], [], [[k]], inputs=[sensor], outputs=["T_bc"], name="law")
    fam = dict(params=baseline, carbody="lmo")
    V = np.array([20.0, 40.0])
    got = workbench.steady_curving(fam | {"controller": K}, V).yR[""]
    passive = workbench.steady_curving(fam, V).yR[""]
    model = workbench.as_model(fam)
    g = model.G[:, model.actuators.index("T_bc")]
    want = [np.linalg.solve(model.K, curving_loads(model, v, 1.0) + g * k * reading(v))[model.dofs.index("y_b")]
            for v in V]
    assert np.allclose(got, want, rtol=1e-9, atol=0)
    assert np.all(np.abs(got - passive) > 0.01 * np.abs(passive))


def test_curve_readings_follow_the_track_geometry(baseline):
    """Kinematic check of the gyro and accelerometer signs against the geometry the
    relative sensors see.  The RPB's curving loads carry the secondary preloads
    K_c·off_lat and K_b·off_yaw at each truck (Eq. 10.1.x extension): measured here as
    ∂F/∂K_c and ∂F/∂K_b along the F_bc/T_bc columns.  With the track at lateral
    y_track(x) = −off_lat(x) and heading ψ(x) = −off_yaw(x) relative to the carbody's
    tangent, a body following the track at V turns at V·dψ/dx and accelerates at
    V²·d²y_track/dx²; both must equal the sensors' curve readings (c1·V + c2·V²)/R
    (1e-12), and the LMO's centrifugal load on y_c must be −m_c·(accelerometer reading)."""
    import dataclasses
    from plants.model import ACCELEROMETER_CURVE_READING, GYRO_CURVE_READING
    from workbench.analysis.curving import curving_loads
    R, V = 1000.0, 40.0
    def loads(**change):
        m = workbench.as_model(dict(params=dataclasses.replace(baseline, **change), carbody="rpb"))
        return m, curving_loads(m, V, R)
    m0, F0 = loads()
    dKc = 1e3
    dKb = 1e3
    _, Fc = loads(K_c=baseline.K_c + dKc)
    _, Fb = loads(K_b=baseline.K_b + dKb)
    cols = lambda a: np.column_stack([m0.G[:, m0.actuators.index(f"{a}{s}")] for s in "12"])
    off_lat = np.linalg.lstsq(cols("F_bc"), (Fc - F0) / dKc, rcond=None)[0]
    off_yaw = np.linalg.lstsq(cols("T_bc"), (Fb - F0) / dKb, rcond=None)[0]
    x = np.array([baseline.L, -baseline.L])
    psi, y_track = -off_yaw, -off_lat
    turn_rate = V * (psi[0] - psi[1]) / (x[0] - x[1])               # V·dψ/dx
    accel = V**2 * 2 * y_track[0] / x[0] ** 2                       # y_track(0) = 0, dy/dx(0) = 0
    assert y_track[0] == pytest.approx(y_track[1], rel=1e-9)        # symmetric about the centre
    c1, c2 = GYRO_CURVE_READING
    a1, a2 = ACCELEROMETER_CURVE_READING
    assert turn_rate == pytest.approx((c1 * V + c2 * V**2) / R, rel=1e-12)
    assert accel == pytest.approx((a1 * V + a2 * V**2) / R, rel=1e-9)
    lmo = workbench.as_model(dict(params=baseline, carbody="lmo"))    # no secondary preloads
    assert curving_loads(lmo, V, R)[lmo.dofs.index("y_c")] == pytest.approx(
        -baseline.m_c * (a1 * V + a2 * V**2) / R, rel=1e-12)


def test_unstable_speeds_carry_a_status_and_no_number(baseline):
    s = score(dict(params=baseline, carbody="lmo"), speeds=["100 mph", "210 mph"], speed_range=(1, 100))
    fast = s.row("210 mph")
    assert not fast["stable"] and fast["status"].startswith("unstable (ζ = -")
    assert "iso_awd_m_s2" not in fast and "rms_te_m" not in fast
    crossing = s.stability["crossings"][0]
    assert crossing["direction"] == "loses" and crossing["speed_ft_s"] == pytest.approx(293.7, abs=0.2)


def test_stability_over_range_matches_a_dense_eigenvalue_grid(baseline):
    """RPB with ε = (1,1,1): unstable between 96 and 237 ft/s (§9.4); the scorecard's
    crossings bracket sign changes of max Re λ on an independent 4000-point grid."""
    fam = dict(params=baseline, carbody="rpb", eps=(1, 1, 1))
    st = score(fam, speeds=["100 mph"], speed_range=(1, 100), margins=False).stability
    V = np.linspace(1, 100, 4000)
    a = np.linalg.eigvals(system_matrix(workbench.as_model(fam), V)).real.max(axis=-1)
    flips = V[np.flatnonzero(np.sign(a[1:]) != np.sign(a[:-1]))]
    assert len(flips) == len(st["crossings"]) == 2
    for f, c in zip(flips, st["crossings"]):
        assert abs(c["speed_m_s"] - f) < 0.05
    assert [c["direction"] for c in st["crossings"]] == ["loses", "regains"]
    assert math.isclose(st["crossings"][0]["speed_ft_s"], 96.0, abs_tol=0.5)


def test_controllers_reading_rail_relative_positions_are_refused(baseline):
    """Absolute positions (from the rail) are not sensors: a controller reading one is not
    scored as if a vehicle could carry it; nor is a full-state bound."""
    from controllers.design import DesignProblem, lqr
    K = ct.ss([], [], [], [[-1e5]], inputs=["y_c"], outputs=["F_bc"], name="k")
    with pytest.raises(ValueError, match=r"controller input 'y_c': a position relative to the rail"):
        score(dict(params=baseline, carbody="lmo"), K, speeds=["100 mph"])
    with pytest.raises(ValueError, match=r"is a full-state bound"):
        score(dict(params=baseline, carbody="lmo"), lqr(DesignProblem(baseline, "lmo")), speeds=["100 mph"])
    with pytest.raises(ValueError, match=r"a TransferFunction has no signal names"):
        controllers.as_controller(ct.tf([1], [1, 1]))


def test_compare_refuses_what_it_cannot_rank(baseline):
    from workbench import compare
    fam = dict(params=baseline, carbody="lmo")
    a = score(fam, speeds=["100 mph"], speed_range=(1, 50), margins=False)
    with pytest.raises(ValueError, match=r"two scorecards are named"):
        compare([a, a])
    with pytest.raises(ValueError, match=r"expected a list of scorecards"):
        compare(a)
    with pytest.raises(ValueError, match=r"sentence\(5\): expected an index into the 1 speeds"):
        compare([a]).sentence(5)
    # every design unstable: the sentence says so instead of an empty list
    b = score(fam, speeds=["300 mph"], speed_range=(1, 50), margins=False)
    assert not b.rows[0]["stable"]
    assert compare([b]).sentence(0).startswith("At 300 mph, no design is stable:")


@pytest.mark.parametrize("ext", [".mat", ".npz"])
def test_thesis_law_file_carries_its_vehicle(tmp_path, baseline, ext):
    """params_si (a table) survives both formats (npz holds it as names + values), so the
    law is scored on its own vehicle from the file alone."""
    from controllers import gains_controller, relative_steering
    K = gains_controller(relative_steering(baseline, (1, 1, 0)), "lmo", name="law")
    p = baseline.replace(B_b=1.5e5)
    params = {k: v for k, v in p.to_dict().items() if v is not None}
    K2 = load_controller(save_controller(tmp_path / f"law{ext}", K, params_si=params))
    assert K2.meta["params_si"] == pytest.approx(params, rel=0, abs=0)
    assert baseline.replace(**K2.meta["params_si"]) == p


def test_analyses_take_a_closed_loop_with_a_scheduled_controller(baseline):
    """Margins and steady curving accept the ClosedLoop itself: a scheduled controller is
    taken at the speed asked for, so the numbers equal those of the closed model built at
    that speed by hand (the controller's matrices at V closed around the vehicle)."""
    import control as ct

    from controllers import ScheduledController
    k = controllers.steering_scale(baseline)
    K1 = ct.ss([[-80.0]], [[80.0]], [[-0.2 * k]], [[0.0]], inputs=["dy_rel"], outputs=["T_bc"], name="s")
    K2 = ct.ss([[-120.0]], [[120.0]], [[-0.1 * k]], [[0.0]], inputs=["dy_rel"], outputs=["T_bc"], name="s")
    S = ScheduledController([(1 / 80.0, K1), (1 / 20.0, K2)])
    fam = dict(params=baseline, carbody="lmo")
    loop = workbench.closed_loop(fam, S)
    for V in (30.0, 60.0):
        by_hand = workbench.as_model(dict(fam, controller=S(V)))
        got, want = workbench.loop_margins(loop, V, "T_bc"), workbench.loop_margins(by_hand, V, "T_bc")
        assert got.to_dict() == want.to_dict()
        c = workbench.steady_curving(loop, [V]).yR[""]
        assert c == pytest.approx(workbench.steady_curving(by_hand, [V]).yR[""], rel=0, abs=0)
    both = workbench.steady_curving(loop, [30.0, 60.0]).yR[""]
    assert both[0] != both[1]                       # the schedule really differs between the speeds


def test_stability_maps_and_root_loci_take_a_closed_loop(baseline):
    """A ClosedLoop with a fixed controller maps exactly like the family mapping holding that
    controller (the same models per value); a scheduled one is refused with the reason."""
    import control as ct

    from controllers import ScheduledController
    k = controllers.steering_scale(baseline)
    K = ct.ss([[-80.0]], [[80.0]], [[-0.2 * k]], [[0.0]], inputs=["dy_rel"], outputs=["T_bc"], name="lag")
    fam = dict(params=baseline, carbody="lmo")
    values, speeds = np.linspace(0.5, 1.5, 5) * baseline.f, np.linspace(20.0, 80.0, 7)
    a = workbench.stability_map(workbench.closed_loop(fam, K), "f", values, speeds)
    b = workbench.stability_map(dict(fam, controller=K), "f", values, speeds)
    assert np.array_equal(a.abscissa, b.abscissa)
    ra = workbench.root_locus(workbench.closed_loop(fam, K), "f", values[:3], speed=40.0)
    rb = workbench.root_locus(dict(fam, controller=K), "f", values[:3], speed=40.0)
    assert np.array_equal(ra.poles, rb.poles)
    S = ScheduledController([(1 / 80.0, K), (1 / 20.0, K)])
    with pytest.raises(ValueError, match="take the scheduled controller at one speed"):
        workbench.stability_map(workbench.closed_loop(fam, S), "f", values, speeds)
