"""Shared vehicles and controllers of the time-domain tests (loaded once per worker)."""
from pathlib import Path

import pytest

import controllers
import plants

ROOT = Path(__file__).resolve().parents[3]
SAVED = ROOT / "reports" / "designs" / "controllers"
V100 = 44.704          # 100 mph, m/s


@pytest.fixture(scope="session")
def params():
    return plants.presets.thesis_baseline()


@pytest.fixture(scope="session")
def saved():
    """The design study's saved controllers by short name."""
    files = {"rpb_h2": "rc-rpb-h2-100-mph-order-31-wash-out-0.05-hz.mat", "lmo_h2": "rc-lmo-h2-100-mph-order-16-wash-out-0.05-hz.mat",
             "rpb_whole": "whole-range-fixed-rpb.mat", "lmo_whole": "whole-range-fixed-lmo.mat",
             "rpb_hinf": "rc-rpb-hinf-100-mph-order-59-wash-out-0.05-hz.mat", "rpb_lqg": "rc-rpb-lqg-ltr-q-0.1-100-mph-order-39-wash-out-0.05-hz.mat"}
    out = {k: controllers.load_controller(SAVED / f) for k, f in files.items()}
    out["rpb_steering"] = _steering(out)
    return out


def _steering(saved):
    """The design study's RPB steering law, rebuilt from its saved scheduled base (the
    steering path and separation at the study's corners)."""
    from controllers.io import vertex_paths
    from controllers.scheduled import ScheduledController
    from workbench.steering import steering_law
    vs = [controllers.load_controller(f) for f in vertex_paths(SAVED / "whole-range-scheduled-rpb.mat")]
    base = ScheduledController([(float(K.meta["theta"][0]), K) for K in vs], name="scheduled")
    fam = {"params": plants.presets.thesis_baseline(), "carbody": "rpb", "truck": "rc"}
    return steering_law(base, fam, steer_hz=0.5, separate_hz=0.8)
