"""The scheduled synthesis in two named steps: LPVProblem.build (validated once, frozen)
and synthesize; the problem data are what the LMIs see (cheap: no solve here)."""
import dataclasses

import numpy as np
import pytest

from plants import ModelError
from controllers.design.lpv_synthesis import LPVProblem, scale_for_lmis


@pytest.fixture(scope="module")
def rpb_problem(baseline):
    return LPVProblem.build(baseline, "rpb")


def test_problem_is_frozen_and_shares_the_speed_independent_matrices(rpb_problem):
    pr = rpb_problem
    with pytest.raises(dataclasses.FrozenInstanceError):
        pr.trim = 0.5
    assert len(pr.A_v) == len(pr.B1_v) == 2 and pr.speed_lo < pr.speed_hi
    assert pr.sensors == tuple(f"{k}{s}" for s in "12" for k in
                               ("dy_rel", "dv_rel", "dphi_rel", "domega_rel", "omega_b"))
    # wash-out on the displacement and gyro channels only, appended after the plant states
    assert len(pr.washout_select) == 6 and pr.A_v[0].shape[0] == pr.n_plant + 6
    assert pr.E.shape == (6, len(pr.sensors))


def test_scaled_data_are_the_scaling_of_the_vertex_plants(rpb_problem):
    pr = rpb_problem
    again = scale_for_lmis(pr.A_v, pr.B1_v, pr.B2, pr.C1, pr.C2, pr.D11, pr.D12, pr.D21)
    for a, b in zip(again.lmi_args, pr.scaled.lmi_args):
        for x, y in zip(a if isinstance(a, list) else [a], b if isinstance(b, list) else [b]):
            assert np.array_equal(x, y)
    assert np.log2(pr.scaled.w0) == round(np.log2(pr.scaled.w0))


@pytest.mark.parametrize("kw", [dict(carbody="tram"), dict(sensors=["omega_c"]), dict(trim=1.5),
                                dict(sensors=["dy_rel", "dy_rel"]), dict(solver="NOPE")])
def test_build_validates_once(baseline, kw):
    kw = {"carbody": "lmo", **kw}
    with pytest.raises(ModelError):
        LPVProblem.build(baseline, **kw)
