"""to_statespace returns a plain control.StateSpace; the facts of its construction live in
the frozen Realization that realize() returns, so no python-control operation can drop them."""
import dataclasses

import control as ct
import numpy as np
import pytest

import plants
from plants.statespace import Realization, realize, to_statespace


@pytest.fixture(scope="module")
def rpb(baseline):
    return plants.build(baseline, "rpb", speed=60.0)


def test_realization_holds_the_facts_and_the_same_system(rpb):
    r = rpb.realize(pade_order=3)
    assert isinstance(r, Realization) and isinstance(r.system, ct.StateSpace)
    sys = rpb.to_statespace(pade_order=3)
    for a, b in zip((sys.A, sys.B, sys.C, sys.D), (r.system.A, r.system.B, r.system.C, r.system.D)):
        assert np.array_equal(a, b)
    assert r.pade_orders == (3, 3, 3) and r.vehicle_states == len(rpb.state_names)
    assert r.system.nstates == r.vehicle_states + sum(r.pade_orders)
    assert r.order is None and r.hankel_singular_values is None
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.pade_scale = 1.0
    # not hidden on the StateSpace, where an operation would drop them silently
    for name in ("pade_orders", "dropped_outputs", "vehicle_states", "pade_scale"):
        assert not hasattr(sys, name)
    assert realize(rpb).pade_scale == rpb.realize().pade_scale


def test_reduced_realization_carries_the_truncation(rpb):
    r = rpb.realize(reduced_order=12, outputs=["a_c1"], inputs=["y_rf"])
    assert r.vehicle_states == 0 and r.order == r.system.nstates == 12
    assert r.full_order == to_statespace(rpb, outputs=["a_c1"], inputs=["y_rf"]).nstates
    assert r.error_bound == pytest.approx(2 * r.hankel_singular_values[12 - r.n_unstable:].sum())
