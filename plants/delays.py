"""Padé approximations of pure delays, realised as cascades of low-order sections.

The [n/n] Padé approximant of e^{-τs} is the all-pass θ_n(-τs/2)/θ_n(τs/2), θ_n
the reverse Bessel polynomial, so its poles are 2/τ times the poles of the
delay-normalised Bessel filter (``scipy.signal.besselap(n, norm='delay')``,
which finds them by a robust root iteration rather than from polynomial
coefficients).  Each real pole or complex pair becomes one first- or
second-order all-pass section with unit DC gain, scaled so that its A matrix
has entries of the size of the pole (gains √(2a): each section, and so the
cascade, is balanced, both Gramians the identity); the sections are cascaded.
No high-order polynomial is ever formed.  The cascade is still intrinsically
non-normal: ``eigvals`` of ``pade_delay(0.34, 56)``'s A (entries below 900)
misses its poles by tens of per cent, so read them from the construction.

Accuracy, measured (|P(jω) − e^{-jωτ}| ≤ 1e-3): up to ωτ ≈ 0.8 n for n = 4,
≈ 1.1 n for n = 8, ≈ 1.6 n for n = 32.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.signal import besselap

from .errors import ModelError

#: Largest order computed as one Padé approximant; longer delays are split.
MAX_SECTION_ORDER = 48
#: Largest total Padé order (states of one delay chain) that is realised; more is
#: refused with a :class:`~plants.errors.ModelError` before any array is allocated.
#: 2000 covers the RPB at 30 Hz down to about 5 mph (1713 states; its 15.24 m carbody
#: gap alone needs ωτ + 2 ≈ 1290); raise it by assigning ``plants.delays.MAX_PADE_ORDER``.
MAX_PADE_ORDER = 2000


def auto_order(tau: float, omega_max: float) -> int:
    """Padé order that keeps the delay's error below ~1e-3 up to ``omega_max`` (rad/s)."""
    if tau <= 0:
        return 0
    return max(4, int(math.ceil(omega_max * tau)) + 2)


def check_order(order, what: str = "pade_order") -> None:
    """Refuse a total Padé order above :data:`MAX_PADE_ORDER` (read at call time)."""
    if order > MAX_PADE_ORDER:
        raise ModelError(
            f"{what} = {order}: exceeds plants.delays.MAX_PADE_ORDER = {MAX_PADE_ORDER} "
            f"states; lower bandwidth_hz or pade_order, or raise plants.delays.MAX_PADE_ORDER")


def _allpass_sections(tau: float, order: int):
    _, p, _ = besselap(order, norm="delay")
    p = 2.0 * np.asarray(p) / tau
    sections = []
    for pole in p:
        if abs(pole.imag) < 1e-12 * abs(pole):
            a = -pole.real
            g = math.sqrt(2.0 * a)
            sections.append((np.array([[-a]]), np.array([[g]]), np.array([[g]]), np.array([[-1.0]])))
        elif pole.imag > 0:
            a = -2.0 * pole.real            # s^2 + a s + w^2
            w = abs(pole)
            g = math.sqrt(2.0 * a)
            sections.append((np.array([[0.0, w], [-w, -a]]), np.array([[0.0], [g]]),
                             np.array([[0.0, -g]]), np.array([[1.0]])))
    return sections


def pade_delay(tau: float, order: int):
    """State space (A, B, C, D) of an order-``order`` Padé approximation of e^{-τs}.

    ``order = 0`` or ``tau = 0`` gives the identity (no states).  Orders above
    :data:`MAX_SECTION_ORDER` are realised as equal sub-delays in cascade.
    """
    if not (isinstance(order, (int, np.integer)) and order >= 0):
        raise ModelError(f"pade_order = {order!r}: expected an integer >= 0")
    if tau < 0 or not math.isfinite(tau):
        raise ModelError(f"delay {tau!r} s: must be finite and >= 0")
    check_order(order)
    if order == 0 or tau == 0:
        return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1))
    n_split = -(-order // MAX_SECTION_ORDER)
    base, extra = divmod(order, n_split)
    sections = []
    for i in range(n_split):
        sections += _allpass_sections(tau / n_split, base + (1 if i < extra else 0))
    return cascade(sections)


def cascade(sections, *, taps: bool = False):
    """Series connection u → S1 → S2 → … → y of SISO state-space sections.

    Returns (A, B, C, D); with ``taps=True`` also the list of (C, D) of the signal
    before the first section and after each section (the chain's intermediate outputs).
    """
    n = sum(s[0].shape[0] for s in sections)
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    # running output of the chain so far: y = Cy x + Dy u
    Cy = np.zeros((1, n))
    Dy = np.ones((1, 1))
    tapped = [(Cy.copy(), Dy.copy())]
    i = 0
    for a, b, c, d in sections:
        k = a.shape[0]
        sl = slice(i, i + k)
        A[sl, sl] = a
        A[sl, :] += b @ Cy            # section input is the chain output so far
        B[sl] = b @ Dy
        Cy = d @ Cy
        Cy[:, sl] += c
        Dy = d @ Dy
        tapped.append((Cy.copy(), Dy.copy()))
        i += k
    return (A, B, Cy, Dy, tapped) if taps else (A, B, Cy, Dy)
