"""Designed controllers in a study: ``[[controllers]] type = "loop_shaping" | "lqr" | "lqg" |
"h2" | "hinf" | "file"``, each designed (or read) for every model it applies to.

A design table names the problem (``design_speed``, ``sensors``, ``actuators``, ``noise``,
``weights``, ``actuator_lag``, ``delay_bandwidth_hz``) and the method's own options; the
design routine runs when the study is read, and a failure names the key path."""
from __future__ import annotations

from pathlib import Path

from plants import ParameterError
from plants.units import speed_to_si

from .study_tables import StudyError, _err

PROBLEM_KEYS = ("design_speed", "sensors", "actuators", "noise", "weights", "actuator_lag",
                "delay_bandwidth_hz")

#: method keys of each design type (besides the problem keys)
METHOD_KEYS = {
    "loop_shaping": ("sensor", "crossover_hz", "washout_hz"),
    "lqr": (),
    "lqg": ("ltr", "reduce"),
    "h2": ("reduce",),
    "hinf": ("method", "gamma_tol", "time_limit_s", "reduce"),
    "file": ("file",),
    "fixed": ("sensors", "washout_hz", "rolloff_hz", "lead", "tune_range", "design_speeds", "zeta_min"),
    "scheduled": ("sensors", "schedule_range", "trim"),
}


def own_keys(kind):
    """All keys a design controller table of ``kind`` may carry (besides the common ones)."""
    if kind in ("fixed", "scheduled"):
        return METHOD_KEYS[kind] + ("noise", "weights")
    return METHOD_KEYS[kind] + (() if kind == "file" else PROBLEM_KEYS)


def _names(c, key, where, path):
    v = c.get(key)
    if v is None:
        return None
    if not (isinstance(v, list) and v and all(isinstance(x, str) and x for x in v)):
        raise _err(where, f"{path}.{key}", f"expected a non-empty list of signal names, got {v!r}")
    return tuple(v)


def parse(kind, c, where, path, base_dir):
    """Validated values of one design table (no synthesis yet)."""
    values = {}
    if kind == "file":
        f = c.get("file")
        if not isinstance(f, str) or not f.strip():
            raise _err(where, f"{path}.file", f"expected a controller file name (.mat or .npz), got {f!r}")
        p = Path(f)
        values["file"] = p if (p.is_absolute() or base_dir is None) else base_dir / p
        return values
    if kind in ("fixed", "scheduled"):
        return _parse_fixed(c, where, path, base_dir)
    if "design_speed" in c:
        try:
            values["speed"] = speed_to_si(c["design_speed"], f"{path}.design_speed")
        except ParameterError as exc:
            raise StudyError(f"{where}: {exc}") from None
    for key in ("sensors", "actuators"):
        values[key] = _names(c, key, where, path)
    for key in ("noise", "weights", "actuator_lag"):
        if key in c:
            if not isinstance(c[key], dict) and not (key == "weights" and isinstance(c[key], str)):
                raise _err(where, f"{path}.{key}", f"expected a table, got {c[key]!r}")
            values[key] = c[key]
    if isinstance(values.get("weights"), str) and base_dir is not None:
        values["weights"] = str(base_dir / values["weights"])
    for key in ("delay_bandwidth_hz", "crossover_hz", "washout_hz", "ltr", "gamma_tol", "time_limit_s", "reduce"):
        if key in c:
            v = c[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
                raise _err(where, f"{path}.{key}", f"expected a number > 0, got {v!r}")
            values[key] = float(v)
    for key in ("sensor", "method"):
        if key in c:
            if not isinstance(c[key], str):
                raise _err(where, f"{path}.{key}", f"expected a string, got {c[key]!r}")
            values[key] = c[key]
    return values


def _parse_fixed(c, where, path, base_dir):
    values = {}
    if "sensors" in c:
        values["sensors"] = _names(c, "sensors", where, path)
    for key in ("washout_hz", "rolloff_hz", "zeta_min", "trim"):
        if key in c:
            v = c[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0 or (key == "trim" and v > 1):
                raise _err(where, f"{path}.{key}",
                           f"expected a number {'in (0, 1]' if key == 'trim' else '> 0'}, got {v!r}")
            values[key] = float(v)
    if "lead" in c:
        if not isinstance(c["lead"], bool):
            raise _err(where, f"{path}.lead", f"expected true or false, got {c['lead']!r}")
        values["lead"] = c["lead"]
    for key in ("tune_range", "design_speeds", "schedule_range"):
        if key in c:
            v = c[key]
            if not (isinstance(v, list) and v):
                raise _err(where, f"{path}.{key}", f"expected a list of speeds, got {v!r}")
            try:
                values[key] = tuple(speed_to_si(x, f"{path}.{key}[{i}]") for i, x in enumerate(v))
            except ParameterError as exc:
                raise StudyError(f"{where}: {exc}") from None
    for key in ("tune_range", "schedule_range"):
        if key in values and (len(values[key]) != 2 or not values[key][0] < values[key][1]):
            raise _err(where, f"{path}.{key}", f"expected [low, high] with low < high, got {c[key]!r}")
    for key in ("noise", "weights"):
        if key in c:
            values[key] = c[key]
    return values


def synthesise(kind, values, family, default_speed):
    """(controller Design, label) for one model; errors are ValueErrors naming the cause."""
    from controllers import design as dz
    from controllers.io import load_controller
    if kind == "file":
        K = load_controller(values["file"])
        meta = getattr(K, "meta", {})
        for key in ("carbody", "truck"):
            if key in meta and meta[key] != family[key]:
                raise ValueError(f"{values['file']}: the controller was made for {key} {meta[key]!r}, "
                                 f"this model is {family[key]!r}")
        speed = meta.get("speed_m_s", [None])
        d = dz.Design(K, meta.get("method", "file"), None, {"file": str(values["file"]), "meta": meta},
                      name=f"from {Path(values['file']).name}")
        return d, f"{d.method} from {Path(values['file']).name}" + (
            f" ({speed[0] / 0.44704:.0f} mph)" if speed and speed[0] else "")
    if kind == "fixed":
        opts = {k: values[k] for k in ("sensors", "washout_hz", "rolloff_hz", "lead", "zeta_min", "noise",
                                        "weights") if k in values}
        if "tune_range" in values:
            opts["speed_range"] = values["tune_range"]
        if "design_speeds" in values:
            opts["design_speeds"] = values["design_speeds"]
        d = dz.fixed_structured(family["params"], family["carbody"], family["truck"], family["yaw_secondary"], **opts)
        return d, d.name
    if kind == "scheduled":
        opts = {k: values[k] for k in ("sensors", "noise", "weights", "trim") if k in values}
        if "schedule_range" in values:
            opts["speed_range"] = values["schedule_range"]
        d = dz.scheduled(family["params"], family["carbody"], family["truck"], family["yaw_secondary"], **opts)
        return d, d.name
    V = values.get("speed", default_speed)
    problem = dz.DesignProblem(family["params"], family["carbody"], family["truck"], family["yaw_secondary"],
                               speed=V, actuators=values.get("actuators"), sensors=values.get("sensors"),
                               noise=values.get("noise"), weights=values.get("weights"),
                               actuator_lag=values.get("actuator_lag"),
                               delay_bandwidth_hz=values.get("delay_bandwidth_hz", 10.0))
    mph = f"{V / 0.44704:.0f} mph"
    if kind == "loop_shaping":
        opts = {k: values[k] for k in ("sensor", "crossover_hz", "washout_hz") if k in values}
        d = dz.loop_shaping(problem, **opts)
        return d, f"{d.name} ({mph})"
    if kind == "lqr":
        d = dz.lqr(problem)
        return d, f"LQR bound ({mph})"
    if kind == "lqg":
        d = dz.lqg(problem, ltr=values.get("ltr"))
    elif kind == "h2":
        d = dz.h2(problem)
    elif kind == "hinf":
        d = dz.hinf(problem, **{k: values[k] for k in ("method", "gamma_tol", "time_limit_s") if k in values})
    else:
        raise StudyError(f"internal: unknown design type {kind!r}")
    if "reduce" in values:
        d = dz.reduce_order(d, tol=values["reduce"])
    order = f", order {d.controller.nstates}" if "reduction" in d.info else ""
    return d, f"{d.name} ({mph}{order})"
