"""Human-response frequency weightings for lateral acceleration.

ISO 2631-1:1997, Annex A (Table A.2 and Eqs. A.1–A.4), weighting W_d (horizontal
x/y, seated/standing): band limiting high-pass f1 = 0.4 Hz and low-pass
f2 = 100 Hz (Butterworth, Q1 = 1/√2), acceleration–velocity transition
f3 = f4 = 2 Hz with Q4 = 0.63, no upward step, gain K = 1:

    H_h = s²/(s² + ω1 s/Q1 + ω1²)      H_l = ω2²/(s² + ω2 s/Q1 + ω2²)
    H_t = (1 + s/ω3)/(1 + s/(Q4 ω4) + s²/ω4²)         W_d = K·H_h·H_l·H_t

Sperling ride-comfort weighting for horizontal (lateral) vibration, in the
spectral form (Sperling & Betzhold 1956; as used with UIC 513 and, e.g.,
Apostol, Dumitriu & Mazilu, Appl. Sci. 15 (2025) 507):

    B_w(f) = 0.737 · sqrt[(1.911 f² + (0.25 f²)²) /
                          ((1 − 0.277 f²)² + (1.563 f − 0.0368 f³)²)]

(the vertical one is B_w/1.25) and W_z = [∫ B_w² G_a df]^(1/6.67) with the
acceleration PSD G_a in (cm/s²)²/Hz, f in Hz, over 0.5–30 Hz.
"""
from __future__ import annotations

import numpy as np

ISO_WD = {"f1": 0.4, "f2": 100.0, "f3": 2.0, "f4": 2.0, "Q1": 2 ** -0.5, "Q4": 0.63, "K": 1.0}
SPERLING_BAND_HZ = (0.5, 30.0)


def iso_wd(f_hz) -> np.ndarray:
    """|W_d(j2πf)|, dimensionless (ISO 2631-1 Annex A)."""
    p = ISO_WD
    s = 2j * np.pi * np.asarray(f_hz, dtype=float)
    w1, w2, w3, w4 = (2 * np.pi * p[k] for k in ("f1", "f2", "f3", "f4"))
    Hh = s**2 / (s**2 + w1 * s / p["Q1"] + w1**2)
    Hl = w2**2 / (s**2 + w2 * s / p["Q1"] + w2**2)
    Ht = (1 + s / w3) / (1 + s / (p["Q4"] * w4) + (s / w4) ** 2)
    return np.abs(p["K"] * Hh * Hl * Ht)


def sperling_lateral(f_hz) -> np.ndarray:
    """Sperling comfort weighting B_w(f) for lateral vibration, dimensionless."""
    f = np.asarray(f_hz, dtype=float)
    num = 1.911 * f**2 + (0.25 * f**2) ** 2
    den = (1 - 0.277 * f**2) ** 2 + (1.563 * f - 0.0368 * f**3) ** 2
    return 0.737 * np.sqrt(num / den)


#: ISO 2631-1 Annex C.2.3: approximate reactions to weighted RMS a_w (m/s²) in public
#: transport.  The standard's ranges overlap on purpose.
ISO_COMFORT_RANGES = [
    (0.0, 0.315, "not uncomfortable"), (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"), (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"), (2.0, float("inf"), "extremely uncomfortable"),
]


def iso_comfort_wording(a_w: float) -> str:
    """The standard's wording for a_w (m/s²); where ranges overlap both are given."""
    hits = [text for lo, hi, text in ISO_COMFORT_RANGES if lo <= a_w < hi]
    return " / ".join(hits)


def sperling_wording(w_z: float) -> str:
    """Sperling's ride-comfort scale for W_z."""
    scale = [(1.0, "just noticeable"), (2.0, "clearly noticeable"),
             (2.5, "more pronounced but not unpleasant"), (3.0, "strong, irregular, but still tolerable"),
             (3.25, "very irregular"), (3.5, "extremely irregular, unpleasant, annoying"),
             (4.0, "extremely unpleasant; prolonged exposure intolerable")]
    for limit, text in scale:
        if w_z <= limit:
            return text
    return "extremely unpleasant; prolonged exposure harmful"
