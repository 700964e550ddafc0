"""Numerical health of ``Plant.to_statespace``: what users do next with the system.

The state matrix is block upper triangular, [[A_vehicle, coupling], [0, A_chain]];
the Padé states are scaled so that the coupling is of the vehicle block's size
(README, "State space: how it is built, and its accuracy").  These tests check the
consequences with independent computations: two Riccati solvers, the vehicle's
own eigenvalues, and the vehicle-only LQR.
"""
import control as ct
import numpy as np
import pytest

import plants
from conftest import MPH

CONFIGS = [(c, t) for c in ("lmo", "rpb") for t in ("rc", "riw")]
SPEEDS_MPH = (50, 100, 200)

#: Bryson scales of the LQR test: 1 cm lateral / 10 mrad yaw, 0.1 m/s / 0.1 rad/s
#: rates, 100 kN / 100 kN·m actuators.
POSITION_SCALE, RATE_SCALE, ACTUATOR_SCALE = 1e-2, 1e-1, 1e5


def _plant(carbody, truck, mph):
    params = plants.thesis_baseline() if truck == "rc" else plants.thesis_riw_baseline()
    return plants.build(params, carbody, truck, speed=mph * MPH)


@pytest.fixture(scope="module")
def systems():
    """(plant, default state space) per configuration, built once."""
    out = {}
    for carbody, truck in CONFIGS:
        for mph in SPEEDS_MPH:
            p = _plant(carbody, truck, mph)
            out[carbody, truck, mph] = (p, p.realize())
    return out


def _lqr_weights(plant, real):
    sys, nx = real.system, real.vehicle_states
    rate = np.array([not n.split("_")[0] in ("y", "phi") for n in plant.state_names])
    scale = np.where(rate, RATE_SCALE, POSITION_SCALE)
    Q = np.zeros((sys.nstates, sys.nstates))
    Q[:nx, :nx] = np.diag(scale ** -2.0)
    R = np.eye(len(plant.model.actuators)) * ACTUATOR_SCALE ** -2.0
    return Q, R


@pytest.mark.parametrize("mph", SPEEDS_MPH)
@pytest.mark.parametrize("carbody,truck", CONFIGS)
def test_lqr_slycot_and_scipy_agree_on_actuator_inputs(systems, carbody, truck, mph):
    """control.lqr's default (slycot sb02md, unbalanced Schur method) and
    method='scipy' (balanced) return the same vehicle-state gains within 1e-7 of ‖K‖.

    LQR on the actuator columns of B (F_bc*/T_bc*): the rail chain is uncontrollable
    from them but stable, so the problem is well posed, and because A is block upper
    triangular the vehicle columns of K are the vehicle-only LQR's — a third path.
    Q weights the vehicle states by Bryson's rule (POSITION_SCALE, RATE_SCALE), R the
    actuators (ACTUATOR_SCALE): every configuration's least-damped pole then moves
    left by more than 2.5 1/s (so the gains matter), while the vehicle-only problem
    solves to ~5e-10 on both solvers (so 1e-7 leaves a 200× margin and measures the
    realisation, not the vehicle).  Measured: ≤ 3e-9 scaled; the unscaled realisation
    of the previous release gave 2e-7 … 3e-3 on 11 of these 12 configurations.
    """
    plant, real = systems[carbody, truck, mph]
    sys, nx = real.system, real.vehicle_states
    act = [sys.input_labels.index(a) for a in plant.model.actuators]
    Q, R = _lqr_weights(plant, real)
    K_sly, _, _ = ct.lqr(sys.A, sys.B[:, act], Q, R)
    K_sci, _, _ = ct.lqr(sys.A, sys.B[:, act], Q, R, method="scipy")
    norm = np.linalg.norm(K_sci[:, :nx])
    assert np.linalg.norm(K_sly[:, :nx] - K_sci[:, :nx]) < 1e-7 * norm
    Av, Bv = sys.A[:nx, :nx], sys.B[:nx, act]
    K_veh, _, cl = ct.lqr(Av, Bv, Q[:nx, :nx], R, method="scipy")
    assert np.linalg.norm(K_sci[:, :nx] - K_veh) < 1e-7 * norm
    assert cl.real.max() < plant.poles().real.max() - 2.5


@pytest.mark.parametrize("mph", SPEEDS_MPH)
@pytest.mark.parametrize("carbody,truck", CONFIGS)
def test_vehicle_poles_from_eigvals(systems, carbody, truck, mph):
    """eigvals(A) holds plant.poles() (the vehicle's companion form alone) within
    1e-9·max(1, |λ|); measured 2e-15 … 1e-12.  (Its Padé poles are not to be read
    from eigvals(A): see to_statespace's Notes.)"""
    plant, real = systems[carbody, truck, mph]
    ev = np.linalg.eigvals(real.system.A)
    for lam in plant.poles():
        assert np.min(np.abs(ev - lam)) < 1e-9 * max(1.0, abs(lam))


@pytest.mark.parametrize("mph", SPEEDS_MPH)
@pytest.mark.parametrize("carbody,truck", CONFIGS)
def test_full_system_matches_exact_delays(systems, carbody, truck, mph):
    """Every output and input of the scaled realisation against the exact-delay
    response over 0.1–30 Hz, relative to each channel's peak: < 1e-6 as before the
    scaling (measured 1e-12 … 4e-7, the Padé error of the default orders)."""
    plant, real = systems[carbody, truck, mph]
    sys = real.system
    w = 2 * np.pi * np.logspace(-1, np.log10(30), 300)
    outs, ins = list(sys.output_labels), list(sys.input_labels)
    exact = plant.frequency_response(w, outputs=outs, inputs=ins).data
    H = np.asarray(sys.frequency_response(w).complex).reshape(exact.shape)
    peak = np.abs(exact).max(axis=2, keepdims=True)
    live = peak[..., 0] > 1e-9 * peak.max()          # channels that are not identically 0
    assert np.max((np.abs(H - exact) / (peak + 1e-300))[live]) < 1e-6


@pytest.mark.parametrize("rail_input", ["y_rf", "v_rf"])
@pytest.mark.parametrize("mph", SPEEDS_MPH)
@pytest.mark.parametrize("carbody", ["lmo", "rpb"])
def test_coupling_is_of_vehicle_block_size(carbody, mph, rail_input):
    """The scaling's promise: the Padé states' coupling into the vehicle rows within √2
    of ‖A_vehicle‖₂ (σ a power of two).  Unscaled it reached 2e9 against 5e3 (RPB,
    50 mph).  With ``v_rf`` the rail-position state y_rf (m, unscaled) couples through
    (A B_ẇ + B_w)·D_r, the column that is B's y_rf column in the ``y_rf`` realisation."""
    real = _plant(carbody, "rc", mph).realize(rail_input=rail_input)
    sys, nx = real.system, real.vehicle_states
    first_pade = nx + (rail_input == "v_rf")
    assert sys.state_labels[first_pade].startswith("pade")
    Av, Avr = sys.A[:nx, :nx], sys.A[:nx, first_pade:]
    ratio = np.linalg.norm(Avr, 2) / np.linalg.norm(Av, 2)
    assert 2 ** -0.5 <= ratio <= 2 ** 0.5
    assert np.log2(real.pade_scale) == round(np.log2(real.pade_scale))
    if rail_input == "y_rf":
        np.testing.assert_array_equal(sys.A[:nx, nx:], Avr)


@pytest.mark.parametrize("carbody", ["lmo", "rpb"])
def test_shifted_states_do_not_depend_on_pade_parity(example_vehicle, carbody):
    """x̃ = x − B_ẇ w shifts exactly the rows B_ẇ touches, whatever the Padé order
    (an odd order's all-pass has D = −1, which used to cancel front and rear terms
    and rename v_b ↔ omega_b).  With acceleration gains (B_ẇ = M⁻¹F1 reaches the carbody)."""
    gains = {"D1": 2e5, "D2": 2e5, "D3": 3e4, "D4": 3e4}
    plant = plants.build(example_vehicle, carbody, speed=100 * MPH, gains=gains)
    names = {n: plant.to_statespace(pade_order=n).state_labels for n in (0, 3, 4)}
    nx = len(plant.state_names)
    assert names[0][:nx] == names[3][:nx] == names[4][:nx]
    shifted = [s.removesuffix("_shift") for s in names[3][:nx] if s.endswith("_shift")]
    assert {"v_b1", "omega_b1"} <= set(shifted) or {"v_b", "omega_b"} <= set(shifted)
    v = plant.to_statespace(pade_order=3, rail_input="v_rf").state_labels
    assert v[:nx] == names[3][:nx] and v[nx] == "y_rf"
