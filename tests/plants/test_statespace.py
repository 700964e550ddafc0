"""python-control state space vs the exact-delay frequency response (two independent paths)."""
import control as ct
import numpy as np
import pytest

import plants
from plants import ModelError, SignalError
from plants import delays
from plants.statespace import pade_error
from conftest import MPH

W = 2 * np.pi * np.logspace(-1, np.log10(30), 400)
#: Default-order bound (pade_order=None, 30 Hz): worst pointwise relative error over
#: 0.1–30 Hz of the carbody accelerations.  Measured 1e-8…4e-7 (README table); the
#: bound leaves two decades for other parameter points.
DEFAULT_BOUND = 1e-5


def _ss_response(sys, w, outputs, inputs):
    fr = sys.frequency_response(w)
    H = np.asarray(fr.complex).reshape(len(sys.output_labels), len(sys.input_labels), len(w))
    return H[[sys.output_labels.index(o) for o in outputs]][:, [sys.input_labels.index(i) for i in inputs]]


@pytest.mark.parametrize("carbody", ["lmo", "rpb"])
@pytest.mark.parametrize("mph", [100, 200])
def test_default_pade_meets_bound(baseline, carbody, mph):
    plant = plants.build(baseline, carbody, speed=mph * MPH)
    err = pade_error(plant)
    print(f"{carbody} {mph} mph default order: worst relative error {err:.2e}")
    assert err < DEFAULT_BOUND


#: README table: worst relative error of the carbody accelerations over 0.1–30 Hz for a
#: fixed Padé order per block, (carbody, mph) -> error.
FIXED_ORDER_TABLE = {
    2: {("lmo", 100): 11, ("lmo", 200): 1.0, ("rpb", 100): 2.0e2, ("rpb", 200): 1.1e2},
    4: {("lmo", 100): 8.7, ("lmo", 200): 3.3e-2, ("rpb", 100): 2.6e2, ("rpb", 200): 84},
    8: {("lmo", 100): 1.8e-2, ("lmo", 200): 1.7e-7, ("rpb", 100): 41, ("rpb", 200): 38},
    16: {("lmo", 100): 5.8e-12, ("lmo", 200): 2.0e-11, ("rpb", 100): 10, ("rpb", 200): 6.0e-2},
    32: {("lmo", 100): 5.1e-12, ("lmo", 200): 2.0e-11, ("rpb", 100): 7.6e-3, ("rpb", 200): 7.4e-11},
}
#: Below this the entry is the realisation's rounding, not the Padé approximant's error.
ROUNDING_LEVEL = 1e-9


@pytest.mark.parametrize("order", sorted(FIXED_ORDER_TABLE))
def test_fixed_orders_match_readme_table(baseline, order):
    """Each fixed order's error is the README's: within 25 % where it is the Padé
    approximant's own (the table has two significant digits; a different approximant or
    realisation moves it by more), and below ROUNDING_LEVEL where the table shows
    rounding (~1e-11).  The unscaled realisation gave 2.7e-8 at RPB 200 mph, order 32."""
    for (carbody, mph), table in FIXED_ORDER_TABLE[order].items():
        err = pade_error(plants.build(baseline, carbody, speed=mph * MPH), order)
        if table < ROUNDING_LEVEL:
            assert err < ROUNDING_LEVEL, (carbody, mph, err)
        else:
            assert table / 1.25 < err < table * 1.25, (carbody, mph, err, table)


def test_pade_order_is_capped(baseline):
    """issue 9: a huge bandwidth or order is refused before any array is allocated,
    naming the order asked for and the limit; raising the limit lets it through."""
    plant = plants.build(baseline, "rpb", speed=100 * MPH)
    with pytest.raises(ModelError, match=r"MAX_PADE_ORDER = 2000.*raise plants\.delays\.MAX_PADE_ORDER"):
        plant.to_statespace(bandwidth_hz=1e9)
    with pytest.raises(ModelError, match=r"sum = 3000000"):
        plant.to_statespace(pade_order=10**6)
    with pytest.raises(ModelError, match=r"pade_order = 5000"):
        delays.pade_delay(1.0, 5000)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(delays, "MAX_PADE_ORDER", 81)     # default orders 13 + 56 + 13 = 82
        with pytest.raises(ModelError, match="= 81"):
            plant.to_statespace()
        mp.setattr(delays, "MAX_PADE_ORDER", 82)
        assert plant.to_statespace().nstates == 12 + 82


@pytest.mark.parametrize("carbody,truck,yaw", [("lmo", "rc", "parallel"), ("rpb", "riw", "parallel"),
                                               ("lmo", "rc", "series"), ("rpb", "rc", "series")])
def test_all_outputs_and_actuator_inputs_agree(example_vehicle, carbody, truck, yaw):
    p = example_vehicle if truck == "rc" else plants.thesis_riw_baseline().replace(B_b=1e5)
    gains = {"D1": 2e5, "D2": 2e5, "D3": 3e4, "D4": 3e4, "D5": 500.0, "D6": 500.0, "D7": 1e5}
    plant = plants.build(p, carbody, truck, yaw, speed=150 * MPH, gains=gains)
    sys = plant.to_statespace()
    assert isinstance(sys, ct.StateSpace)
    inputs = list(sys.input_labels)
    outputs = list(sys.output_labels)
    assert inputs == ["y_rf"] + [a for a in plant.inputs if a != "y_rf"]
    exact = plant.frequency_response(W, outputs=outputs, inputs=inputs).data
    approx = _ss_response(sys, W, outputs, inputs)
    scale = np.abs(exact).max(axis=2, keepdims=True) + 1e-300
    assert np.max(np.abs(approx - exact) / scale) < 1e-6
    # poles: the vehicle's plus stable Padé poles
    ev = np.linalg.eigvals(sys.A)
    for lam in plant.poles():
        assert np.min(np.abs(ev - lam)) < 1e-8 * max(1, abs(lam))
    assert sys.nstates == len(plant.state_names) + sum(plant.realize().pade_orders)


def test_truck_acceleration_needs_rail_velocity_input(baseline):
    plant = plants.build(baseline, "lmo", speed=100 * MPH)
    with pytest.raises(ModelError, match="v_rf"):
        plant.to_statespace(outputs=["da_rel"])
    # the default output set leaves it out rather than failing
    default = plant.realize()
    assert "da_rel" not in default.system.output_labels and "da_rel" in default.dropped_outputs
    sys = plant.to_statespace(outputs=["da_rel", "a_c", "te"], rail_input="v_rf")
    exact = plant.frequency_response(W, outputs=["da_rel", "a_c", "te"])
    H = _ss_response(sys, W, ["da_rel", "a_c", "te"], ["v_rf"])
    # v_rf = s·y_rf, so G_v = G_y / s
    np.testing.assert_allclose(H[:, 0, :], exact.data[:, 0, :] / (1j * W), rtol=1e-6)


def test_named_signals_and_states(baseline):
    sys = plants.build(baseline, "rpb", speed=100 * MPH).to_statespace(pade_order=4)
    assert {"a_c1", "a_c2", "te1", "te2", "dphi_rel2", "y_b1"} <= set(sys.output_labels)
    assert sys.input_labels == ["y_rf", "F_bc1", "F_bc2", "T_bc1", "T_bc2"]
    assert sys.state_labels[:4] == ["y_c", "v_c_shift", "phi_c", "omega_c_shift"] or \
        sys.state_labels[0] == "y_c"
    assert any(s.startswith("pade") for s in sys.state_labels)


def test_bad_signal_names(baseline):
    plant = plants.build(baseline, "lmo", speed=30.0)
    with pytest.raises(SignalError, match="a_c9"):
        plant.frequency_response(W, outputs=["a_c9"])
    with pytest.raises(SignalError, match="T_bc1"):
        plant.frequency_response(W, inputs=["T_bc1"])
    with pytest.raises(SignalError, match="F_x"):
        plant.to_statespace(inputs=["F_x"])
    with pytest.raises(ModelError, match="pade_order"):
        plant.to_statespace(pade_order=-1)


def test_carbody_point_output(baseline):
    plant = plants.build(baseline, "rpb", speed=100 * MPH)
    fr = plant.frequency_response(W, outputs=["a_c1", "a_c2", "a_c", plant.carbody_acceleration_at(0.5)])
    # acceleration is linear along the body: a(ρ=0.5) = (a_c + a_c1)/2
    np.testing.assert_allclose(fr("a_c@0.5"), (fr("a_c") + fr("a_c1")) / 2, rtol=1e-10)
    np.testing.assert_allclose(fr("a_c"), (fr("a_c1") + fr("a_c2")) / 2, rtol=1e-10)


def test_frequency_response_is_batched_and_exact_delay(baseline):
    """The truck-mean-rail term of te is exact: at the node frequencies of Eq. 4.3.3 the
    in-phase factor (1+e^{-jωτ})/2 vanishes, so te equals y_b's response there."""
    V = 100 * MPH
    plant = plants.build(baseline, "lmo", speed=V)
    tau = baseline.wheelbase / V
    nodes = 2 * np.pi * (2 * np.arange(4) + 1) / (2 * tau)
    fr = plant.frequency_response(nodes, outputs=["te", "y_b"])
    np.testing.assert_allclose(fr("te"), fr("y_b"), rtol=1e-12, atol=1e-15)
