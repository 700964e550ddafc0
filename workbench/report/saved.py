"""Saved controllers beside a report: ``controllers/<design-slug>.mat`` for every design
that has one (thesis laws included, as the static controllers they are), u = K y with
the plant's signal names, MATLAB-readable; see :mod:`controllers.io`."""
from __future__ import annotations

import numpy as np

from .markdown import slug


def controller_of(design):
    """(controller StateSpace, method, design speed or None, extra fields) of a study
    design, or None (passive, or a full-state bound that no vehicle can carry)."""
    from controllers import gains_controller
    if design.bound:
        return None
    if design.synthesis is not None:
        d = design.synthesis
        speeds = [s["speed_m_s"] for s in d.info["per_speed"]] if d.method == "fixed" else d.speed_m_s
        return d.controller, d.method, speeds, {}
    gains = design.family.get("gains")
    if gains is None or not any(np.asarray(list(dict(gains).values()), float)):
        return None
    K = gains_controller(gains, design.family["carbody"], name=slug(design.name).replace("-", "_").replace(".", "_"))
    extra = {"params_si": {k: v for k, v in design.family["params"].to_dict().items() if v is not None},
             "note": "thesis law (Eqs. 6.2.1-6.2.2) on the vehicle with params_si"}
    return K, design.controller.get("type", "gains"), None, extra


def controller_files(study, out_dir) -> dict:
    """Write every design's controller under ``out_dir/controllers``; {design name: path or
    [paths]}.  The whole-range designs get the names external checks look for:
    ``whole-range-fixed-<carbody>.mat`` and ``whole-range-scheduled-<carbody>-vertex1/2.mat``
    (each vertex with ``theta`` = 1/V, s/m, and ``schedule = "affine in 1/V"``)."""
    from controllers.design import SCHEDULE_RULE
    from controllers.io import save_controller
    files = {}
    folder = out_dir / "controllers"
    for d in study.designs:
        cfg = dict(carbody=d.family["carbody"], truck=d.family["truck"], yaw_secondary=d.family["yaw_secondary"])
        inner = getattr(d.synthesis, "controller", None)
        if getattr(inner, "scheduled", False):
            folder.mkdir(exist_ok=True)
            paths = []
            # vertex 1: the low speed (θ large), vertex 2: the high speed
            for k, (theta, K) in enumerate(sorted(zip(inner.theta, inner.vertices), key=lambda t: -t[0]), start=1):
                rel = f"controllers/whole-range-scheduled-{cfg['carbody']}-vertex{k}.mat"
                save_controller(out_dir / rel, K, method="scheduled", speed_m_s=list(inner.speed_range_m_s),
                                theta=theta, schedule=SCHEDULE_RULE, **cfg)
                paths.append(rel)
            files[d.name] = paths
            continue
        got = controller_of(d)
        if got is None:
            continue
        K, method, speed, extra = got
        folder.mkdir(exist_ok=True)
        rel = (f"controllers/whole-range-fixed-{cfg['carbody']}.mat" if method == "fixed"
               else f"controllers/{slug(d.name)}.mat")
        save_controller(out_dir / rel, K, method=method, speed_m_s=speed, **cfg, **extra)
        files[d.name] = rel
    return files
