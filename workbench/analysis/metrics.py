"""The scorecard's metrics, defined once: what each is, its unit, which way is better, and
how it is read from a stable :class:`workbench.analysis.scorecard.ScorecardRow`.

:func:`workbench.analysis.compare.compare` (its ranking and sentence), the report's
comparison tables (:mod:`workbench.app.report.comparison`), the targets of a whole-range
design (:mod:`workbench.app.report.targets`) and ``railwb compare`` take the name, unit and
direction of a metric from :data:`METRICS`; each of them chooses *which* metrics it shows
(by key, in its own order)."""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from plants.units import FT, INCH

LOWER, HIGHER = "lower", "higher"
#: the unit of a pure number
DIMENSIONLESS = "1"


@dataclass(frozen=True)
class Metric:
    """One scorecard metric.

    key : its name (unit-suffixed), as in :attr:`Comparison.best` and the report's JSON
    label : what it is, as said in a sentence ('ISO 2631 a_w (worst location)')
    unit : its unit as printed ('m/s²', 'in', …; :data:`DIMENSIONLESS` for a pure number)
    better : 'lower' or 'higher'
    field : the :class:`ScorecardRow` field it is read from
    read : a stable row → the value (None where the row has no such number)
    short : its name in a terse line or a table header ('ISO a_w')
    header : the report's column header (default ``short [unit]``)
    by_size : ranked by its size |value| (the control power: absorbed power is not free)
    """

    key: str
    label: str
    unit: str
    better: str
    field: str
    read: Callable
    short: str
    header: str = ""
    by_size: bool = False

    def __post_init__(self):
        if self.better not in (LOWER, HIGHER):
            raise ValueError(f"metric {self.key!r}: better = {self.better!r}; expected 'lower' or 'higher'")
        if not self.unit:
            raise ValueError(f"metric {self.key!r}: give its unit ({DIMENSIONLESS!r} for a pure number)")
        if not self.header:
            object.__setattr__(self, "header", self.short + (f" [{self.unit}]" if self.shown_unit else ""))

    @property
    def shown_unit(self) -> str:
        """The unit as printed beside a number ('' for a pure number)."""
        return "" if self.unit == DIMENSIONLESS else self.unit

    def rank(self, value):
        """The number it is ranked by: |value| for a metric ranked by size."""
        return None if value is None else (abs(value) if self.by_size else value)

    def best(self, values):
        """The best of ``values`` (already :meth:`rank`-ed): the least or the largest."""
        return (min if self.better == LOWER else max)(values)

    def meets(self, value, bound) -> bool:
        """Whether ``value`` is at least as good as ``bound`` (no :meth:`rank`)."""
        return value <= bound if self.better == LOWER else value >= bound

    def beats(self, a, b) -> bool:
        """Whether ``a`` is strictly better than ``b``."""
        a, b = self.rank(a), self.rank(b)
        return a < b if self.better == LOWER else a > b


def _worst_truck_te_in(r):
    return max(r.rms_te_m.values()) / INCH


def _worst_truck_curving_in_ft(r):
    y = r.curving_yR_m2
    return None if not y else max(abs(v) for v in y.values()) / (INCH * FT)


def _db(g):
    """Gain margin in dB (no crossing on that side: +inf, i.e. unlimited)."""
    return math.inf if g is None else 20 * math.log10(g)


def _worst_loop(f):
    """The least of f(loop margins) over the closed-loop-stable loops (None: no number)."""
    def read(r):
        vals = [f(m) for m in r.margins.values() if m["closed_loop_stable"]]
        vals = [v for v in vals if v is not None]
        return min(vals) if vals else None
    return read


METRICS = (
    Metric("asd_peak_g2_per_hz", "ASD hunting peak (worst location)", "g²/Hz", LOWER, "asd_peak_g2_per_hz",
           lambda r: r.asd_peak_g2_per_hz, "ASD peak"),
    Metric("rms_g", "RMS carbody acceleration 0.3–30 Hz (worst location)", "g", LOWER, "rms_g",
           lambda r: r.rms_g, "RMS"),
    Metric("iso_awd_m_s2", "ISO 2631 a_w (worst location)", "m/s²", LOWER, "iso_awd_m_s2",
           lambda r: r.iso_awd_m_s2, "ISO a_w"),
    Metric("sperling_wz", "Sperling W_z (worst location)", DIMENSIONLESS, LOWER, "sperling_wz",
           lambda r: r.sperling_wz, "Sperling W_z"),
    Metric("rms_te_in", "RMS tracking error (worst truck)", "in", LOWER, "rms_te_m", _worst_truck_te_in, "RMS TE"),
    Metric("control_power_hp", "|control power|", "hp", LOWER, "control_power_hp",
           lambda r: r.control_power_hp, "power", header="power [hp] (best: least in size)", by_size=True),
    Metric("curving_in_ft", "steady-curving error (worst truck)", "in·ft", LOWER, "curving_yR_m2",
           _worst_truck_curving_in_ft, "curving y_b·R, worst truck"),
    Metric("multiloop_disk_alpha", "multi-loop disk margin", DIMENSIONLESS, HIGHER, "multiloop",
           lambda r: (r.multiloop or {}).get("disk_alpha"), "multi-loop disk α"),
    Metric("gm_upper_db", "gain margin above the nominal gain (worst loop)", "dB", HIGHER, "margins",
           _worst_loop(lambda m: _db(m["gain_margin_upper"])), "min GM upper"),
    Metric("gm_lower_db", "gain margin below the nominal gain (worst loop)", "dB", HIGHER, "margins",
           _worst_loop(lambda m: math.inf if m["gain_margin_lower"] is None else -_db(m["gain_margin_lower"])),
           "min GM lower", header="min GM lower [dB below]"),
    Metric("pm_abs_deg", "size of the phase margin (worst loop)", "deg", HIGHER, "margins",
           _worst_loop(lambda m: None if m["phase_margin_deg"] is None else abs(m["phase_margin_deg"])),
           "min |PM|"),
    Metric("loop_disk_alpha", "disk margin of one loop (worst loop)", DIMENSIONLESS, HIGHER, "margins",
           _worst_loop(lambda m: m["disk_alpha"]), "min loop disk α"),
)

BY_KEY = {m.key: m for m in METRICS}


def metric(key: str) -> Metric:
    """The metric named ``key``."""
    try:
        return BY_KEY[key]
    except KeyError:
        raise KeyError(f"metric {key!r}: expected one of {list(BY_KEY)}") from None


def metrics(*keys) -> tuple:
    """The metrics named ``keys``, in that order."""
    return tuple(metric(k) for k in keys)
