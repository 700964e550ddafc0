"""Controllers, designs and design problems pickle by their plain data (python-control's
StateSpace does not, #1162): what comes back is the same law bit for bit, so a synthesis
can run as a task on another process."""
import pickle

import control as ct
import numpy as np

import plants
from controllers.design import Design, DesignProblem
from controllers.protocol import FixedController
from controllers.scheduled import ScheduledController


def _ss(seed, name="K"):
    rng = np.random.default_rng(seed)
    return ct.ss(-np.eye(3) + 0.1 * rng.standard_normal((3, 3)), rng.standard_normal((3, 2)),
                 rng.standard_normal((1, 3)), rng.standard_normal((1, 2)), inputs=["dphi_rel1", "dphi_rel2"],
                 outputs=["T_b1"], states=[f"x{i}" for i in range(3)], name=name)


def _same(a, b):
    return (all(np.array_equal(getattr(a, m), getattr(b, m)) for m in "ABCD")
            and list(a.input_labels) == list(b.input_labels) and list(a.output_labels) == list(b.output_labels)
            and list(a.state_labels) == list(b.state_labels) and a.name == b.name)


def test_a_scheduled_controller_pickles_to_the_same_law():
    K = ScheduledController([(1 / 100.0, _ss(1)), (1 / 10.0, _ss(2))], name="s", outside="error",
                            meta={"carbody": "rpb"})
    K2 = pickle.loads(pickle.dumps(K))
    assert K2.theta == K.theta and K2.outside == "error" and K2.meta == K.meta and K2.name == "s"
    for v in (10.0, 37.3, 100.0):                      # the interpolated law, not only the vertices
        assert _same(K(v), K2(v))


def test_a_fixed_controller_and_a_design_pickle_whole():
    F = FixedController(_ss(3), {"method": "file"})
    F2 = pickle.loads(pickle.dumps(F))
    assert _same(F.system, F2.system) and F2.meta == F.meta
    d = Design(_ss(4), "lqg", None, {"solver": "x", "h2_norm": {"lyapunov": 1.5}}, True, "n")
    d2 = pickle.loads(pickle.dumps(d))
    assert _same(d.controller, d2.controller) and (d2.method, d2.info, d2.implementable, d2.name) == \
        ("lqg", d.info, True, "n")


def test_a_design_problem_is_rebuilt_to_the_same_plant():
    """The problem travels by its arguments; rebuilt, its generalised plant is identical
    (the same arithmetic on the same numbers)."""
    P = DesignProblem(plants.presets.thesis_baseline(), "lmo", speed="150 mph", noise={"a_c": 0.002},
                      weights={"effort_T": "1/(3000 N*m)"}, delay_bandwidth_hz=8.0)
    P2 = pickle.loads(pickle.dumps(P))
    assert _same(P.plant, P2.plant) and P2.to_dict() == P.to_dict()
