"""The generalised plant of a design problem against independent computations: H2 norms
of performance outputs from the rail input equal the RMS values obtained by integrating
the workbench's exact-delay responses against Φ = A·V/ω²; the track-relative plant has
no rail-position integrator; bad names, weights and noise are refused by name."""
import math

import numpy as np
import pytest
import scipy.linalg as sl

import workbench
from controllers.design import DesignProblem, DesignWeights, weights_from
from plants import ModelError, ParameterError, SignalError
from plants.units import MPH
from workbench.analysis.response import rail_response
from workbench.analysis.ride import DEFAULT_ROUGHNESS, rail_psd


def _h2_from_rail(problem, output):
    """RMS of ``output`` (physical unit) with only the rail input: Lyapunov on the plant."""
    A = np.asarray(problem.plant.A)
    B = np.asarray(problem.plant.B)[:, :1]
    C = np.asarray(problem.plant.C)[list(problem.plant.output_labels).index(output)]
    X = sl.solve_continuous_lyapunov(A, -B @ B.T)
    return math.sqrt(C @ X @ C) * problem.performance_scale[output][0]


@pytest.mark.parametrize("carbody,out", [("lmo", "te"), ("rpb", "te1"), ("rpb", "te2")])
def test_h2_of_tracking_error_equals_the_exact_delay_rms(baseline, carbody, out):
    """Two independent paths: Lyapunov on the Padé design plant (rail velocity as white
    noise of intensity A·V) and rms_tracking_error (exact delays, 0…∞ with the analytic
    tail, rtol 1e-4).  The Padé all-pass is exact in magnitude, so they agree to the
    integral's own accuracy; asserted 2e-4."""
    P = DesignProblem(baseline, carbody, speed="100 mph")
    exact = workbench.rms_tracking_error(P.family, [P.speed], output=out).rms_m[0]
    assert _h2_from_rail(P, out) == pytest.approx(exact, rel=2e-4)


def _wd_design(f):
    """|H_h·H_t| of ISO 2631-1 W_d without the 100 Hz band limit, typed from Annex A."""
    s = 2j * np.pi * f
    w1, w3, w4 = 2 * np.pi * 0.4, 2 * np.pi * 2.0, 2 * np.pi * 2.0
    Hh = s**2 / (s**2 + w1 * s / 2 ** -0.5 + w1**2)
    Ht = (1 + s / w3) / (1 + s / (0.63 * w4) + (s / w4) ** 2)
    return np.abs(Hh * Ht)


@pytest.mark.parametrize("carbody,out,loc", [("lmo", "ride", "a_c"), ("rpb", "ride_rear", "a_c2"),
                                             ("rpb", "ride_centre", "a_c")])
def test_h2_of_weighted_acceleration_equals_frequency_integration(baseline, carbody, out, loc):
    """σ² = ∫₀^∞ |W_d(jω) G_a(jω)|² A V/ω² dω with the exact-delay G_a (workbench) on a
    dense log grid 1e-3…1e4 rad/s (W_d ~ ω² at low and 1/ω at high frequency make both
    tails negligible) against the H2 norm of the design plant (Padé chain at 30 Hz):
    agreement 1e-4 (Padé and quadrature)."""
    P = DesignProblem(baseline, carbody, speed="100 mph", delay_bandwidth_hz=30.0)
    w = np.logspace(-3, 4, 200001)
    G = rail_response(P.model, loc, [P.speed], w)[0]
    integrand = np.abs(_wd_design(w / (2 * np.pi)) * G) ** 2 * rail_psd(w, P.speed, DEFAULT_ROUGHNESS)
    exact = math.sqrt(np.trapezoid(integrand * w, np.log(w)))
    assert _h2_from_rail(P, out) == pytest.approx(exact, rel=1e-4)


def test_track_relative_plant_has_no_integrator_and_is_stabilisable(baseline):
    """Stable passive vehicle at 100 mph: every pole of the generalised plant is in the open
    left half plane (no rail-position integrator); at 200 mph the RPB is unstable (V_c 287
    ft/s) and the unstable modes are controllable from the yaw torques (PBH test)."""
    P = DesignProblem(baseline, "rpb", speed="100 mph")
    assert np.linalg.eigvals(np.asarray(P.plant.A)).real.max() < -1e-3
    from controllers.design.scaling import scale
    sp = scale(DesignProblem(baseline, "rpb", speed="200 mph"))      # balanced: a meaningful rank test
    A, B2 = sp.A, sp.B2
    lam = np.linalg.eigvals(A)
    assert np.sum(lam.real > 0) == 2                                 # the unstable hunting pair
    for l in lam[lam.real > 0]:
        sv = np.linalg.svd(np.hstack([A - l * np.eye(len(A)), B2]), compute_uv=False)
        assert sv[-1] > 1e-6 * sv[0]


def test_vehicle_plant_is_the_exact_actuator_to_sensor_path(baseline):
    """The delay-free path u → y of the design problem equals the exact-delay frequency
    response of the vehicle model from the actuator to the sensor (the rail delays are in
    the disturbance path only): 1e-9 relative."""
    P = DesignProblem(baseline, "rpb", speed="150 mph")
    G = P.vehicle_plant()
    w = np.array([0.5, 3.0, 12.0, 60.0])
    plant = workbench.as_model(P.family)
    import plants
    pl = plants.Plant(plant, P.speed)
    for a in P.actuators:
        fr = pl.frequency_response(w, outputs=["dphi_rel1", "omega_b2", "a_c1"], inputs=[a])
        for o in ("dphi_rel1", "omega_b2", "a_c1"):
            got = np.array([complex(np.asarray(G[o, a](1j * x)).ravel()[0]) for x in w])
            assert np.allclose(got, fr(o, a), rtol=1e-9, atol=1e-12 * np.abs(fr(o, a)).max())


def test_bad_problem_inputs_are_named(baseline):
    with pytest.raises(SignalError, match=r"sensor 'omega_c': not an output of the LMO vehicle"):
        DesignProblem(baseline, "lmo", sensors=["dy_rel", "omega_c"])
    with pytest.raises(SignalError, match=r"actuator 'T_bc3': this vehicle's actuators are"):
        DesignProblem(baseline, "rpb", actuators=["T_bc1", "T_bc3"])
    with pytest.raises(ModelError, match=r"sensor 'y_b': not a bogie measurement"):
        DesignProblem(baseline, "lmo", sensors=["y_b"])
    with pytest.raises(SignalError, match=r"noise: 'a_c2' is not one of the problem's sensors"):
        DesignProblem(baseline, "lmo", noise={"a_c2": 1e-3})
    with pytest.raises(ParameterError, match=r"noise.a_c: '1 m/s' has dimension"):
        DesignProblem(baseline, "lmo", noise={"a_c": "1 m/s"})
    with pytest.raises(ParameterError, match=r"weights.ride: '1/m' has dimension"):
        DesignProblem(baseline, "lmo", weights={"ride": "1/m"})
    with pytest.raises(ParameterError, match=r"weights.comfort: unknown weight"):
        weights_from({"comfort": 1.0})
    with pytest.raises(ParameterError, match=r"weights.tracking = -1.0: expected a finite number >= 0"):
        DesignWeights(tracking=-1.0)
    with pytest.raises(ParameterError, match=r"speed = 0.0: must be > 0"):
        DesignProblem(baseline, "lmo", speed=0.0)


def test_weights_with_units_are_inverse_levels(baseline):
    """'1/(3 mm)' of tracking error is 333.3 1/m; the tracking row of C1 is weight × te."""
    w = weights_from({"tracking": "1/(3 mm)", "ride": "1/(0.1 m/s**2)", "effort_T": "1/(2 kN*m)"})
    assert w.tracking == pytest.approx(1 / 0.003) and w.ride == pytest.approx(10.0)
    assert w.effort_T == pytest.approx(5e-4)
    P = DesignProblem(baseline, "lmo", speed=100 * MPH, weights=w)
    assert P.performance_scale["te"] == (pytest.approx(0.003), "m")
    j = list(P.plant.output_labels).index("effort_T_bc")
    assert np.asarray(P.plant.D)[j, list(P.plant.input_labels).index("T_bc")] == pytest.approx(5e-4)
