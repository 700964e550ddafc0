"""Study files (TOML): which vehicle, models, controllers, speeds, ride goals and report
sections.  Errors name the file, the key path (``controllers[2].eps``) and what was
expected; unknown keys are errors."""
from __future__ import annotations

import hashlib
import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import plants
from plants import ModelError, ParameterError
from plants.units import speed_to_si

SECTIONS = ("stability", "root_locus", "map", "asd", "ride", "tracking", "curving", "power",
            "margins", "comparison", "replication")
CONTROLLER_TYPES = ("none", "relative_steering", "passive_asymmetric", "gains")


class StudyError(ValueError):
    """A study file is malformed; the message names file, key path and expectation."""


#: The embedded default study (the README's main job): the thesis baseline.
DEFAULT_STUDY = {
    "study": {
        "name": "thesis-baseline",
        "title": "Thesis baseline vehicle: passive, relative steering and passive asymmetric",
        "speeds": ["100 mph", "150 mph", "200 mph"],
        "speed_range": ["1 m/s", "150 m/s"],
        "sections": [s for s in SECTIONS if s != "replication"],
    },
    "vehicle": {"preset": "thesis_baseline"},
    "models": [
        {"carbody": "lmo", "truck": "rc"}, {"carbody": "rpb", "truck": "rc"},
        {"carbody": "lmo", "truck": "riw", "vehicle": {"preset": "thesis_riw_baseline"}},
        {"carbody": "rpb", "truck": "riw", "vehicle": {"preset": "thesis_riw_baseline"}},
    ],
    "controllers": [
        {"type": "none"},
        {"type": "relative_steering", "eps": [1.0, 0.0, 0.0], "trucks": ["rc"]},
        {"type": "relative_steering", "eps": [1.0, 1.0, 1.0], "trucks": ["rc"]},
        {"type": "passive_asymmetric", "sigma_k": 0.25, "sigma_b": 0.5, "trucks": ["rc"],
         "vehicle": {"preset": "thesis_example_vehicle"}},
    ],
}


@dataclass(frozen=True)
class Design:
    """One model × controller: a plant family plus how it was made."""

    name: str
    family: dict
    model: dict
    controller: dict
    gain_param: str | None          # a scalar the root locus runs over, if any
    gain_value: float | None


@dataclass(frozen=True)
class Study:
    name: str
    title: str
    speeds: tuple
    speed_range: tuple
    sections: tuple
    designs: list
    ride_goals: list
    source: dict = field(repr=False)
    origin: str = "<embedded default>"

    @property
    def digest(self) -> str:
        """SHA-256 of the study's canonical JSON (the report's provenance)."""
        return hashlib.sha256(json.dumps(self.source, sort_keys=True, default=str).encode()).hexdigest()


def _err(where, path, msg):
    return StudyError(f"{where}: {path}: {msg}")


def _check_keys(table, allowed, where, path):
    if not isinstance(table, dict):
        raise _err(where, path, f"expected a table, got {type(table).__name__}")
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise _err(where, f"{path}.{unknown[0]}" if path else unknown[0],
                   f"unknown key; expected one of {sorted(allowed)}")


def _vehicle(table, where, path, base=None):
    _check_keys(table, {"preset", "params", "overrides"}, where, path)
    try:
        if "params" in table:
            if "preset" in table:
                raise _err(where, path, "give either 'preset' (with 'overrides') or 'params', not both")
            p = plants.params_from_mapping(table["params"], where=f"{path}.params")
        else:
            name = table.get("preset", None)
            if name is None:
                if base is None:
                    raise _err(where, path, "expected 'preset' or 'params'")
                p = base
            else:
                if name not in plants.PRESETS:
                    raise _err(where, f"{path}.preset", f"unknown preset {name!r}; expected one of "
                               f"{sorted(plants.PRESETS)}")
                p = plants.PRESETS[name]()
        if "overrides" in table:
            p = plants.params_from_mapping(table["overrides"], base=p, where=f"{path}.overrides")
    except ParameterError as exc:
        raise StudyError(f"{where}: {exc}") from None
    return p


def _speeds(values, where, path):
    if not isinstance(values, list) or not values:
        raise _err(where, path, "expected a non-empty list of speeds (e.g. ['100 mph'])")
    out = []
    for i, v in enumerate(values):
        try:
            s = speed_to_si(v)
        except ParameterError as exc:
            raise _err(where, f"{path}[{i}]", str(exc)) from None
        if not s > 0:
            raise _err(where, f"{path}[{i}]", f"speed {v!r} must be > 0")
        out.append(s)
    return tuple(out)


def parse_study(doc: dict, where: str = "<embedded default>", base_dir: Path | None = None) -> Study:
    """Validate a study document (the TOML as a dict) and build its designs."""
    import controllers as ctl
    _check_keys(doc, {"study", "vehicle", "models", "controllers", "ride_goals"}, where, "")
    st = doc.get("study", {})
    _check_keys(st, {"name", "title", "speeds", "speed_range", "sections"}, where, "study")
    name = st.get("name", "study")
    speeds = _speeds(st.get("speeds", ["100 mph"]), where, "study.speeds")
    rng = _speeds(st.get("speed_range", ["1 m/s", "150 m/s"]), where, "study.speed_range")
    if len(rng) != 2 or not rng[0] < rng[1]:
        raise _err(where, "study.speed_range", "expected [low, high] with low < high")
    sections = st.get("sections", [s for s in SECTIONS if s != "replication"])
    for i, s in enumerate(sections):
        if s not in SECTIONS:
            raise _err(where, f"study.sections[{i}]", f"unknown section {s!r}; expected {list(SECTIONS)}")
    base = _vehicle(doc.get("vehicle", {"preset": "thesis_baseline"}), where, "vehicle")
    models = doc.get("models", [{"carbody": "lmo", "truck": "rc"}])
    ctrls = doc.get("controllers", [{"type": "none"}])
    for key, val in (("models", models), ("controllers", ctrls)):
        if not isinstance(val, list) or not val:
            raise _err(where, key, "expected a non-empty array of tables")
    designs = []
    for i, m in enumerate(models):
        path = f"models[{i}]"
        _check_keys(m, {"carbody", "truck", "yaw_secondary", "vehicle", "name"}, where, path)
        for key, allowed in (("carbody", plants.CARBODIES), ("truck", plants.TRUCKS),
                             ("yaw_secondary", plants.YAW_SECONDARIES)):
            if key in m and m[key] not in allowed:
                raise _err(where, f"{path}.{key}", f"{m[key]!r}: expected one of {list(allowed)}")
        mp = _vehicle(m["vehicle"], where, f"{path}.vehicle", base) if "vehicle" in m else base
        for j, c in enumerate(ctrls):
            cpath = f"controllers[{j}]"
            _check_keys(c, {"type", "eps", "sigma_k", "sigma_b", "l_k", "l_b", "K_b0", "gains",
                            "trucks", "vehicle", "name"}, where, cpath)
            kind = c.get("type", "none")
            if kind not in CONTROLLER_TYPES:
                raise _err(where, f"{cpath}.type", f"{kind!r}: expected one of {list(CONTROLLER_TYPES)}")
            truck = m.get("truck", "rc")
            if truck not in c.get("trucks", list(plants.TRUCKS)):
                continue
            p = _vehicle(c["vehicle"], where, f"{cpath}.vehicle", mp) if "vehicle" in c else mp
            gains, gp, gv, label = None, None, None, "passive"
            try:
                if kind == "relative_steering":
                    eps = c.get("eps")
                    if not (isinstance(eps, list) and len(eps) == 3
                            and all(isinstance(x, (int, float)) for x in eps)):
                        raise _err(where, f"{cpath}.eps", f"expected three numbers [ε1, ε2, ε3], got {eps!r}")
                    gains = ctl.relative_steering(p, eps)
                    gp, gv = "eps1", float(eps[0])
                    label = f"steering ε=({', '.join(f'{x:g}' for x in eps)})"
                elif kind == "passive_asymmetric":
                    for key in ("sigma_k", "sigma_b"):
                        if not isinstance(c.get(key), (int, float)):
                            raise _err(where, f"{cpath}.{key}", f"expected a number, got {c.get(key)!r}")
                    p, gains = ctl.passive_asymmetric(p, float(c["sigma_k"]), float(c["sigma_b"]),
                                                      l_k=c.get("l_k"), l_b=c.get("l_b"),
                                                      K_b0=c.get("K_b0"))
                    label = f"asymmetric κ=({c['sigma_k']:g}, {c['sigma_b']:g})"
                elif kind == "gains":
                    gains = ctl.GeneralGains(c.get("gains", {}))
                    label = "gains " + ", ".join(f"{k}={v:g}" for k, v in gains.nonzero().items())
            except ModelError as exc:
                raise _err(where, cpath, str(exc)) from None
            fam = dict(params=p, carbody=m.get("carbody", "lmo"), truck=truck,
                       yaw_secondary=m.get("yaw_secondary", "parallel"), gains=gains)
            try:
                plants.assemble(**fam)
            except ModelError as exc:
                raise _err(where, path, str(exc)) from None
            mname = m.get("name") or (f"{truck.upper()}-{fam['carbody'].upper()}"
                                      + (" series yaw" if fam["yaw_secondary"] == "series" else ""))
            designs.append(Design(f"{mname}, {c.get('name') or label}", fam, dict(m), dict(c), gp, gv))
    goals = []
    from .ride import load_ride_goal
    for i, g in enumerate(doc.get("ride_goals", [])):
        _check_keys(g, {"file"}, where, f"ride_goals[{i}]")
        path = Path(g.get("file", ""))
        if base_dir is not None and not path.is_absolute():
            path = base_dir / path
        try:
            goals.append(load_ride_goal(path))
        except ModelError as exc:
            raise _err(where, f"ride_goals[{i}].file", str(exc)) from None
    return Study(name, st.get("title", name), speeds, rng, tuple(sections), designs, goals, doc, where)


def load_study(path=None) -> Study:
    """Read a study TOML file, or the embedded default when ``path`` is None."""
    if path is None:
        return parse_study(DEFAULT_STUDY)
    path = Path(path)
    if not path.exists():
        raise StudyError(f"{path}: no such study file")
    try:
        doc = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(f"{path}: not valid TOML ({exc})") from None
    return parse_study(doc, str(path), path.parent)
