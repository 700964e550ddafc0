"""Several scorecards side by side: per speed, which design is best on what."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from plants.units import INCH, MPH

#: metric → (what it is, unit, how to read it from a scorecard row, lower is better)
METRICS = {
    "iso_awd_m_s2": ("ISO 2631 a_w (worst location)", "m/s²", lambda r: r["iso_awd_m_s2"], True),
    "asd_peak_g2_per_hz": ("ASD hunting peak (worst location)", "g²/Hz", lambda r: r["asd_peak_g2_per_hz"], True),
    "rms_te_in": ("RMS tracking error (worst truck)", "in", lambda r: max(r["rms_te_m"].values()) / INCH, True),
    "control_power_hp": ("|control power|", "hp", lambda r: abs(r["control_power_hp"]), True),
    "curving_in_ft": ("steady-curving error (worst truck)", "in·ft",
                      lambda r: None if not r.get("curving_yR_m2") else
                      max(abs(v) for v in r["curving_yR_m2"].values()) / (INCH * 0.3048), True),
    "multiloop_disk_alpha": ("multi-loop disk margin", "",
                             lambda r: (r.get("multiloop") or {}).get("disk_alpha"), False),
}


def _num(x, sig=4):
    return f"{x:.{sig}g}"


@dataclass(frozen=True)
class Comparison:
    """``best[i][metric] = (value, [names])`` at ``speeds_m_s[i]`` over the stable designs
    (ties: every design whose value prints the same to 4 digits); ``unstable[i]``: names."""

    names: list
    speeds_m_s: list
    best: list = field(default_factory=list)
    unstable: list = field(default_factory=list)

    def sentence(self, i: int) -> str:
        """One sentence on the ``i``-th speed (index into ``speeds_m_s``)."""
        if isinstance(i, bool) or not isinstance(i, int) or not -len(self.speeds_m_s) <= i < len(self.speeds_m_s):
            raise ValueError(f"sentence({i!r}): expected an index into the {len(self.speeds_m_s)} speeds "
                             f"{[round(v / MPH, 3) for v in self.speeds_m_s]} mph")
        parts = []
        for key, (what, unit, _, lower) in METRICS.items():
            got = self.best[i].get(key)
            if got is None:
                continue
            value, who = got
            word = "least" if key == "control_power_hp" else ("lowest" if lower else "largest")
            what_ = what.lstrip("|").rstrip("|") if key == "control_power_hp" else what
            parts.append(f"{word} {what_}: {', '.join(who)} ({_num(value)}{' ' + unit if unit else ''})")
        head = f"At {self.speeds_m_s[i] / MPH:.3g} mph"
        if not parts:
            return f"{head}, no design is stable: {', '.join(self.unstable[i])}."
        tail = f" Unstable here: {', '.join(self.unstable[i])}." if self.unstable[i] else ""
        return f"{head}, " + "; ".join(parts) + "." + tail

    def to_dict(self) -> dict:
        return {"names": self.names, "speeds_m_s": self.speeds_m_s,
                "best": [{k: {"value": v[0], "designs": v[1]} for k, v in b.items()} for b in self.best],
                "unstable": self.unstable, "sentences": [self.sentence(i) for i in range(len(self.speeds_m_s))]}


def compare(scorecards) -> Comparison:
    """Compare :class:`workbench.scoring.Scorecard` objects scored at the same speeds."""
    from .scoring import Scorecard
    if isinstance(scorecards, Scorecard) or not hasattr(scorecards, "__iter__"):
        raise ValueError("compare: expected a list of scorecards (workbench.score(...) results)")
    cards = list(scorecards)
    if not cards:
        raise ValueError("compare: give at least one scorecard")
    for c in cards:
        if not isinstance(c, Scorecard):
            raise ValueError(f"compare: {type(c).__name__} is not a scorecard; score it first with workbench.score")
    names = [c.name for c in cards]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ValueError(f"compare: two scorecards are named {dup[0]!r}; name them apart (score(..., name=...))")
    speeds = [r["speed_m_s"] for r in cards[0].rows]
    for c in cards[1:]:
        if [r["speed_m_s"] for r in c.rows] != speeds:
            raise ValueError(f"compare: {c.name!r} was scored at other speeds than {cards[0].name!r}")
    best, unstable = [], []
    for i in range(len(speeds)):
        rows = [(c.name, c.rows[i]) for c in cards]
        unstable.append([n for n, r in rows if not r["stable"]])
        b = {}
        for key, (_, _, get, lower) in METRICS.items():
            vals = [(get(r), n) for n, r in rows if r["stable"]]
            vals = [(v, n) for v, n in vals if v is not None and math.isfinite(v)]
            if not vals:
                continue
            top = (min if lower else max)(v for v, _ in vals)
            b[key] = (top, [n for v, n in vals if _num(v) == _num(top)])
        best.append(b)
    return Comparison([c.name for c in cards], speeds, best, unstable)
