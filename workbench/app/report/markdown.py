"""Markdown pieces every report shares: number formatting, tables, ASCII slugs, provenance."""
from __future__ import annotations

import math
from importlib.metadata import PackageNotFoundError, version

import numpy as np

from plants.params import field_units
from plants.units import MPH

#: Greek and symbols in design names, spelled out for file names
_ASCII = {"ε": "eps", "κ": "kappa", "∞": "inf", "→": "to", "σ": "sigma", "ζ": "zeta", "θ": "theta",
          "α": "alpha", "γ": "gamma", "×": "x", "²": "2", "°": "deg", "/": "-"}


def fmt(x, sig=4):
    """Deterministic number formatting (significant digits, '—' for missing)."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    x = float(x)
    if x == 0:
        return "0"
    return f"{x:.{sig}g}"


def slug(text: str) -> str:
    """An ASCII file-name slug: 'RC-LMO, steering ε=(1, 0, 0)' → 'rc-lmo-steering-eps-1-0-0';
    decimal points are kept ('kappa-0.25-0.5')."""
    s = "".join(_ASCII.get(c, c) for c in text.lower())
    keep = "".join(c if (c.isascii() and c.isalnum()) or c == "." else "-" for c in s)
    parts = [p.strip(".") for p in keep.split("-")]
    return "-".join(p for p in parts if p)


def cell(c) -> str:
    """One GFM table cell: ``|`` escaped (``\\|``, which GFM renders as ``|``, in code spans
    too) so a cell such as ``min |PM| [deg]`` stays one column; line breaks become spaces."""
    return str(c).replace("|", "\\|").replace("\n", " ")


def table(header, rows) -> str:
    """A GFM table; every cell (header included) goes through :func:`cell`, the one place
    the reports escape ``|``."""
    line = lambda cells: "| " + " | ".join(cell(c) for c in cells) + " |"
    out = [line(header), "|" + "---|" * len(header)]
    out += [line(r) for r in rows]
    return "\n".join(out)


def provenance_md(study) -> list:
    try:
        ver = version("railwb")
    except PackageNotFoundError:
        ver = "unknown"
    md = ["## Provenance", "", f"- workbench (railwb) version {ver}",
          f"- study `{study.name}` from `{study.origin}`, SHA-256 `{study.digest}`",
          f"- speeds: {', '.join(fmt(v / MPH, 3) + ' mph' for v in study.speeds)}; critical-speed range "
          f"{fmt(study.speed_range[0])}–{fmt(study.speed_range[1])} m/s",
          "- rail input Φ = A·V/ω², A = 1.2566e-6 ft (Eq. 3.11.3), single-sided per rad/s",
          "- ride goals: " + ("; ".join(f"{g.name} ({g.provenance})" for g in study.ride_goals) or "none given"),
          ""]
    seen, units = [], field_units()
    for d in study.designs:
        p = d.family["params"]
        if p not in seen:
            seen.append(p)
    for k, p in enumerate(seen):
        users = [d.name for d in study.designs if d.family["params"] == p]
        md.append(f"Parameter set {k + 1} (used by: {'; '.join(users)}):")
        md.append("")
        md.append(table(["parameter", "value (SI)", "unit"],
                        [[n, fmt(v, 6), units[n] or "–"] for n, v in p.to_dict().items() if v is not None]))
        md.append("")
    return md
