"""Ride quality: carbody lateral acceleration spectral density and its indices (thesis §4.2–4.3)."""
from __future__ import annotations

import csv
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from plants import ModelError, Plant
from plants.presets import ROUGHNESS_A
from plants.units import G_ACCEL, to_si

from .family import as_model
from .response import output_rows, pole_patch, rail_response
from .weighting import (SPERLING_BAND_HZ, iso_comfort_wording, iso_wd, sperling_lateral,
                        sperling_wording)

#: Rail roughness parameter A of Eq. 3.11.3 (welded rail in good condition), m.
DEFAULT_ROUGHNESS = to_si(ROUGHNESS_A, "m", "A")


def rail_psd(omega, speed, roughness: float = DEFAULT_ROUGHNESS):
    """Rail centreline PSD Φ = A·V/ω² (Eq. 3.11.1), single-sided, m² per rad/s."""
    w = np.asarray(omega, dtype=float)
    return roughness * speed / w**2


def _family_and_speeds(plant_or_family, speeds):
    if isinstance(plant_or_family, Plant):
        if speeds is not None:
            raise ModelError("speeds: a Plant has its own speed; pass a family to sweep speeds")
        return plant_or_family.model, np.array([plant_or_family.speed])
    if speeds is None:
        raise ModelError("speeds (m/s) are required with a plant family")
    V = np.atleast_1d(np.asarray(speeds, dtype=float))
    return as_model(plant_or_family), V


@dataclass(frozen=True, eq=False)
class AccelerationPSD:
    """Carbody lateral acceleration spectral density, single-sided, **g²/Hz**.

    ``psd[i, j]`` at ``speeds[i]`` (m/s), ``frequency_hz[j]``; ``location`` is the
    output used.  Asymptotes (same units): ``lfa`` (Eq. 4.2.2), ``hfa`` (Eq. 4.2.5),
    ``hfe`` (Eq. 4.2.6); ``nodes_hz[i]`` the wheelbase nodes (Eq. 4.3.3).
    """

    frequency_hz: np.ndarray
    speeds: np.ndarray
    psd: np.ndarray
    location: str
    approximation: str
    lfa: np.ndarray
    hfa: np.ndarray
    hfe: np.ndarray
    nodes_hz: list
    roughness_m: float
    model: object = field(default=None, repr=False, compare=False)
    output: object = field(default=None, repr=False, compare=False)

    def resolved(self, i: int, band_hz):
        """(f Hz, PSD g²/Hz) at speed ``speeds[i]`` on the object's grid within ``band_hz``
        plus points packed around every lightly damped pole there (f = (Im λ + |Re λ|·tan θ)/2π),
        so a sharp resonance is integrated and its peak found however narrow it is."""
        lo, hi = band_hz
        f = self.frequency_hz[(self.frequency_hz >= lo) & (self.frequency_hz <= hi)]
        if self.model is None:
            return f, self.psd[i][(self.frequency_hz >= lo) & (self.frequency_hz <= hi)]
        extra = pole_patch(self.model, self.speeds[i], 2 * np.pi * lo, 2 * np.pi * hi, n=2001,
                           max_damping=0.2, closed=True) / (2 * np.pi)
        f = np.unique(np.concatenate([f, extra, [lo, hi]]))
        G = rail_response(self.model, self.output, [self.speeds[i]], 2 * np.pi * f,
                          delays=(self.approximation == "exact"))[0]
        w = 2 * np.pi * f
        return f, (G.real**2 + G.imag**2) * rail_psd(w, self.speeds[i], self.roughness_m) * 2 * np.pi / G_ACCEL**2

    def peak(self, band_hz=(0.1, 100.0)):
        """(frequency Hz, PSD g²/Hz) of the largest value in ``band_hz``, per speed, on the
        pole-resolved grid (see :meth:`resolved`)."""
        out_f, out_p = [], []
        for i in range(len(self.speeds)):
            f, p = self.resolved(i, band_hz)
            k = int(np.argmax(p))
            out_f.append(f[k])
            out_p.append(p[k])
        return np.array(out_f), np.array(out_p)

    def to_dict(self) -> dict:
        return {"frequency_hz": self.frequency_hz.tolist(), "speeds_m_s": self.speeds.tolist(),
                "psd_g2_per_hz": self.psd.tolist(), "location": self.location,
                "approximation": self.approximation, "lfa_g2_per_hz": self.lfa.tolist(),
                "hfa_g2_per_hz": self.hfa.tolist(), "hfe_g2_per_hz": self.hfe.tolist(),
                "nodes_hz": [list(n) for n in self.nodes_hz], "roughness_m": self.roughness_m}


def acceleration_psd(plant_or_family, frequency_hz, speeds=None, *, location="a_c",
                     approximation: str = "exact", roughness: float = DEFAULT_ROUGHNESS,
                     ) -> AccelerationPSD:
    """Carbody lateral ASD in g²/Hz (thesis Eq. 4.2.1 with Φ of Eq. 3.11.1).

    ASD(f) = |G_a(jω)|² · A V/ω² · 2π / g²,  ω = 2πf, G_a the rail-to-acceleration
    response at ``location`` ('a_c', 'a_c1', 'a_c2' or a position ρ: ρ·L ahead of
    the centre), with exact delays or, ``approximation='envelope'``, τ → 0 (§3.8).
    One batched solve over all speeds and frequencies.
    """
    if approximation not in ("exact", "envelope"):
        raise ModelError(f"approximation={approximation!r}: expected 'exact' or 'envelope'")
    model, V = _family_and_speeds(plant_or_family, speeds)
    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    if np.any(f <= 0):
        raise ModelError("frequency_hz must be > 0")
    w = 2 * np.pi * f
    o = output_rows(model, location)
    if o.unit != "m/s**2":
        raise ModelError(f"location {o.name!r} is not an acceleration output")
    G = rail_response(model, o, V, w, delays=(approximation == "exact"))
    to_g2hz = 2 * np.pi / G_ACCEL**2
    psd = (G.real**2 + G.imag**2) * (rail_psd(w, 1.0, roughness) * to_g2hz)[None, :] * V[:, None]
    p = model.params
    tau = p.wheelbase / V[:, None]
    lfa = roughness * V[:, None] * w[None, :] ** 2 * to_g2hz
    hfe = (roughness / V[:, None]) * (4 * p.f * p.B_c / (p.m_b * p.m_c)) ** 2 / w[None, :] ** 2 * to_g2hz
    hfa = hfe * np.cos(w[None, :] * tau / 2) ** 2                     # |(1+e^{-jωτ})/2|²
    nodes = [list((2 * np.arange(int(f.max() * 4 * p.k * p.h / v) // 2 + 1) + 1) * v / (4 * p.k * p.h))
             for v in V]
    nodes = [[x for x in n if x <= f.max()] for n in nodes]
    return AccelerationPSD(f, V, psd, o.name, approximation, lfa, hfa, hfe, nodes, roughness, model, o)


def band_mean_square(f_hz, psd, band_hz, weight=None):
    """∫ weight² · psd df over ``band_hz`` (trapezoid on the given grid, which must cover it)."""
    f = np.asarray(f_hz)
    lo, hi = band_hz
    if f[0] > lo * (1 + 1e-9) or f[-1] < hi * (1 - 1e-9):
        raise ModelError(f"frequency grid {f[0]:.3g}–{f[-1]:.3g} Hz does not cover the band {lo}–{hi} Hz")
    m = (f >= lo * (1 - 1e-12)) & (f <= hi * (1 + 1e-12))
    wgt = 1.0 if weight is None else weight(f[m]) ** 2
    return np.trapezoid(psd[..., m] * wgt, f[m], axis=-1)


@dataclass(frozen=True)
class RideIndices:
    """Per speed: RMS acceleration over ``band_hz`` (m/s² and g), ISO 2631-1 W_d weighted
    RMS a_w (m/s², band ``iso_band_hz``) with the standard's wording, Sperling W_z."""

    speeds: np.ndarray
    band_hz: tuple
    rms_m_s2: np.ndarray
    rms_g: np.ndarray
    iso_band_hz: tuple
    iso_awd_m_s2: np.ndarray
    iso_comfort: list
    sperling_wz: np.ndarray
    sperling_comfort: list

    def to_dict(self) -> dict:
        return {"speeds_m_s": self.speeds.tolist(), "band_hz": list(self.band_hz),
                "rms_m_s2": self.rms_m_s2.tolist(), "rms_g": self.rms_g.tolist(),
                "iso_band_hz": list(self.iso_band_hz), "iso_awd_m_s2": self.iso_awd_m_s2.tolist(),
                "iso_comfort": list(self.iso_comfort), "sperling_wz": self.sperling_wz.tolist(),
                "sperling_comfort": list(self.sperling_comfort)}


def ride_indices(asd: AccelerationPSD, band_hz=(0.3, 30.0), iso_band_hz=(0.5, 80.0)) -> RideIndices:
    """RMS, ISO 2631-1 W_d-weighted RMS and Sperling W_z from an :class:`AccelerationPSD`.

    The PSD is converted to (m/s²)²/Hz; ISO: a_w = sqrt(∫ W_d² G df) (Annex A, Eq. 1
    in the frequency domain); Sperling: W_z = (∫ B_w² G df)^(1/6.67), G in (cm/s²)²/Hz.
    The frequency grid of ``asd`` must cover each band; the integrals use the
    pole-resolved grid (:meth:`AccelerationPSD.resolved`), so lightly damped
    resonances are integrated correctly.
    """
    f0 = asd.frequency_hz
    for band in (band_hz, iso_band_hz, SPERLING_BAND_HZ):
        if f0[0] > band[0] * (1 + 1e-9) or f0[-1] < band[1] * (1 - 1e-9):
            raise ModelError(f"frequency grid {f0[0]:.3g}–{f0[-1]:.3g} Hz does not cover the band "
                             f"{band[0]}–{band[1]} Hz")
    lo = min(band_hz[0], iso_band_hz[0], SPERLING_BAND_HZ[0])
    hi = max(band_hz[1], iso_band_hz[1], SPERLING_BAND_HZ[1])
    ms, aw, wz = (np.empty(len(asd.speeds)) for _ in range(3))
    for i in range(len(asd.speeds)):
        f, p = asd.resolved(i, (lo, hi))
        G = p * G_ACCEL**2                                        # (m/s²)²/Hz
        ms[i] = band_mean_square(f, G, band_hz)
        aw[i] = np.sqrt(band_mean_square(f, G, iso_band_hz, iso_wd))
        wz[i] = band_mean_square(f, G * 1e4, SPERLING_BAND_HZ, sperling_lateral) ** (1 / 6.67)
    return RideIndices(asd.speeds, tuple(band_hz), np.sqrt(ms), np.sqrt(ms) / G_ACCEL,
                       tuple(iso_band_hz), aw, [iso_comfort_wording(a) for a in aw], wz,
                       [sperling_wording(x) for x in wz])


@dataclass(frozen=True)
class RideGoal:
    """A ride-goal curve: (frequency Hz, PSD g²/Hz) breakpoints, log-log interpolated,
    with where it comes from.  The workbench ships none (THESIS_NOTES §2)."""

    name: str
    provenance: str
    frequency_hz: np.ndarray = field(repr=False)
    psd_g2_per_hz: np.ndarray = field(repr=False)

    def __post_init__(self):
        f, p = np.asarray(self.frequency_hz, float), np.asarray(self.psd_g2_per_hz, float)
        if f.ndim != 1 or f.shape != p.shape or f.size < 2:
            raise ModelError(f"ride goal {self.name!r}: need >= 2 (frequency, psd) pairs of equal length")
        if np.any(f <= 0) or np.any(p <= 0) or np.any(np.diff(f) <= 0):
            raise ModelError(f"ride goal {self.name!r}: frequencies must increase and all values be > 0")
        if not str(self.provenance).strip():
            raise ModelError(f"ride goal {self.name!r}: a provenance (source) is required")
        object.__setattr__(self, "frequency_hz", f)
        object.__setattr__(self, "psd_g2_per_hz", p)

    def __call__(self, f_hz):
        """Goal PSD at ``f_hz`` (log-log interpolation; NaN outside the breakpoints)."""
        f = np.asarray(f_hz, dtype=float)
        out = 10 ** np.interp(np.log10(f), np.log10(self.frequency_hz), np.log10(self.psd_g2_per_hz))
        return np.where((f >= self.frequency_hz[0]) & (f <= self.frequency_hz[-1]), out, np.nan)

    def exceedance(self, asd: AccelerationPSD):
        """Worst ratio ASD/goal per speed and the frequency (Hz) where it occurs, over the
        overlap of the goal's and the ASD's frequency ranges (pole-resolved grid)."""
        lo = max(self.frequency_hz[0], asd.frequency_hz[0])
        hi = min(self.frequency_hz[-1], asd.frequency_hz[-1])
        if not lo < hi:
            raise ModelError(f"ride goal {self.name!r} ({self.frequency_hz[0]:g}–{self.frequency_hz[-1]:g} Hz) "
                             "does not overlap the ASD's frequency range")
        worst, where = [], []
        for i in range(len(asd.speeds)):
            f, p = asd.resolved(i, (lo, hi))
            ratio = p / self(f)
            j = int(np.nanargmax(ratio))
            worst.append(ratio[j])
            where.append(f[j])
        return np.array(worst), np.array(where)

    def to_dict(self) -> dict:
        return {"name": self.name, "provenance": self.provenance,
                "frequency_hz": self.frequency_hz.tolist(), "psd_g2_per_hz": self.psd_g2_per_hz.tolist()}


def load_ride_goal(path) -> RideGoal:
    """Read a ride goal from TOML (``name``, ``provenance``, ``frequency_hz``,
    ``psd_g2_per_hz`` arrays) or CSV (``# name: …`` and ``# provenance: …`` comment
    lines, then a header ``frequency_hz,psd_g2_per_hz`` and rows)."""
    path = Path(path)
    if not path.exists():
        raise ModelError(f"{path}: no such ride-goal file")
    if path.suffix.lower() == ".toml":
        try:
            doc = tomllib.loads(path.read_text())
        except tomllib.TOMLDecodeError as exc:
            raise ModelError(f"{path}: not valid TOML ({exc})") from None
        unknown = sorted(set(doc) - {"name", "provenance", "frequency_hz", "psd_g2_per_hz"})
        if unknown:
            raise ModelError(f"{path}: unknown key(s) {unknown}")
        for key in ("provenance", "frequency_hz", "psd_g2_per_hz"):
            if key not in doc:
                raise ModelError(f"{path}: missing key {key!r}")
        return RideGoal(doc.get("name", path.stem), doc["provenance"], doc["frequency_hz"],
                        doc["psd_g2_per_hz"])
    meta, rows = {}, []
    with path.open(newline="") as fh:
        lines = [ln for ln in fh]
    for ln in lines:
        if ln.startswith("#") and ":" in ln:
            k, v = ln[1:].split(":", 1)
            meta[k.strip().lower()] = v.strip()
    reader = csv.reader(ln for ln in lines if ln.strip() and not ln.startswith("#"))
    header = next(reader, None)
    if header is None or [h.strip() for h in header] != ["frequency_hz", "psd_g2_per_hz"]:
        raise ModelError(f"{path}: expected the header 'frequency_hz,psd_g2_per_hz'")
    for i, row in enumerate(reader, start=2):
        try:
            rows.append([float(x) for x in row])
        except ValueError:
            raise ModelError(f"{path}: row {i}: expected two numbers, got {row}") from None
    if "provenance" not in meta:
        raise ModelError(f"{path}: missing '# provenance: …' line (where the curve comes from)")
    arr = np.array(rows).reshape(-1, 2)
    return RideGoal(meta.get("name", path.stem), meta["provenance"], arr[:, 0], arr[:, 1])
