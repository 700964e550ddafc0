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


def _file_names(design, got) -> list:
    """The report-relative paths a design's controller is saved under (none: no file)."""
    carbody = design.family["carbody"]
    if getattr(getattr(design.synthesis, "controller", None), "scheduled", False):
        return [f"controllers/whole-range-scheduled-{carbody}-vertex{k}.mat" for k in (1, 2)]
    if got is None:
        return []
    return [f"controllers/whole-range-fixed-{carbody}.mat" if got[1] == "fixed"
            else f"controllers/{slug(design.name)}.mat"]


def controller_files(study, out_dir) -> dict:
    """Write every design's controller under ``out_dir/controllers``; {design name: path or
    [paths]}.  The whole-range designs get the names external checks look for:
    ``whole-range-fixed-<carbody>.mat`` and ``whole-range-scheduled-<carbody>-vertex1/2.mat``
    (each vertex with ``theta`` = 1/V, s/m, and ``schedule = "affine in 1/V"``).  Two
    designs that would land on one file (e.g. two whole-range designs of one kind on one
    carbody) are refused, naming both, before anything is written."""
    from controllers.design import SCHEDULE_RULE
    from controllers.io import save_controller
    from plants import ModelError
    plan, owner = [], {}
    for d in study.designs:
        inner = getattr(d.synthesis, "controller", None)
        got = None if getattr(inner, "scheduled", False) else controller_of(d)
        rels = _file_names(d, got)
        for rel in rels:
            if rel in owner:
                raise ModelError(f"designs {owner[rel]!r} and {d.name!r} would both be saved as {rel}; "
                                 "keep one whole-range design of each kind per carbody in a study")
            owner[rel] = d.name
        if rels:
            plan.append((d, inner, got, rels))
    files = {}
    if plan:
        (out_dir / "controllers").mkdir(exist_ok=True)
    for d, inner, got, rels in plan:
        cfg = dict(carbody=d.family["carbody"], truck=d.family["truck"], yaw_secondary=d.family["yaw_secondary"])
        if getattr(inner, "scheduled", False):
            # vertex 1: the low speed (θ large), vertex 2: the high speed
            for rel, (theta, K) in zip(rels, sorted(zip(inner.theta, inner.vertices), key=lambda t: -t[0])):
                save_controller(out_dir / rel, K, method="scheduled", speed_m_s=list(inner.speed_range_m_s),
                                theta=theta, schedule=SCHEDULE_RULE, **cfg)
            files[d.name] = rels
            continue
        K, method, speed, extra = got
        save_controller(out_dir / rels[0], K, method=method, speed_m_s=speed, **cfg, **extra)
        files[d.name] = rels[0]
    return files
