"""Closed-form transfer-function denominators of the LMO models, typed from the thesis.

Table 3-2 (parameter groups), Table 3-3 (K-B-parallel yaw, n = 6) and
Table 3-4 (K-B-series yaw, n = 7).  These are an independent path to the
characteristic polynomial: nothing here is shared with ``plants``.
"""
from __future__ import annotations


def groups(p, V, truck):
    """Table 3-2 groups; RIW by the substitutions k_s → k², α → 0 (Eqs. 3.5.19–20)."""
    k_s = p.k**2 + (1.0 if truck == "rc" else 0.0)
    alpha = p.alpha if truck == "rc" else 0.0
    g = dict(
        rho_m=p.m_b / p.m_c,
        rho_bb=p.B_b * V / (4 * p.f * p.h**2 * k_s),
        rho_bc=p.B_c * V / (4 * p.f),
        g5=4 * p.f / (p.m_b * V),
        S1=p.K_c * (1 + p.m_b / p.m_c) + 4 * p.K_L,
        S2=p.K_b + 4 * p.K_L * p.k**2 * p.h**2,
        S4=p.K_c + 4 * p.K_L * p.B_c * V / (4 * p.f),
        S5=4 * p.f * p.h**2 * k_s / (p.I_b * V),
        S6=4 * p.f * p.h * alpha * V / (p.I_b * p.r_0),
    )
    g["S3"] = 1 + g["rho_bc"] * (1 + g["rho_m"])
    return g


def table_3_3_denominator(p, V, truck):
    """[c6, c5, …, c0] of Table 3-3 (monic, highest power first)."""
    G = groups(p, V, truck)
    rho_m, rho_bb, rho_bc, g5 = G["rho_m"], G["rho_bb"], G["rho_bc"], G["g5"]
    S1, S2, S3, S4, S5, S6 = (G[f"S{i}"] for i in range(1, 7))
    mb, Ib, Kc, KL = p.m_b, p.I_b, p.K_c, p.K_L
    c6 = 1.0
    c5 = g5 * S3 + S5 * (1 + rho_bb)
    c4 = g5 * S3 * S5 * (1 + rho_bb) + S2 / Ib + S1 / mb + g5**2 * rho_m * rho_bc
    c3 = g5 * (S2 * S3 / Ib + S4 * rho_m / mb) + S5 * (1 + rho_bb) * (S1 / mb + g5**2 * rho_m * rho_bc)
    c2 = (g5 * (S6 + S4 * S5 * rho_m * (1 + rho_bb) / mb)
          + (S2 / Ib) * (S1 / mb + g5**2 * rho_m * rho_bc) + 4 * Kc * KL * rho_m / mb**2)
    c1 = (g5**2 * rho_m * rho_bc * S6 + 4 * Kc * KL * rho_m * S5 * (1 + rho_bb) / mb**2
          + g5 * rho_m * S2 * S4 / (mb * Ib))
    c0 = g5 * Kc * rho_m * S6 / mb + 4 * Kc * KL * rho_m * S2 / (mb**2 * Ib)
    return [c6, c5, c4, c3, c2, c1, c0]


def table_3_4_denominator(p, V, truck):
    """[c7, …, c0] of Table 3-4 (K-B-series yaw secondary)."""
    G = groups(p, V, truck)
    rho_m, rho_bc, g5 = G["rho_m"], G["rho_bc"], G["g5"]
    S1, S2, S3, S4, S5, S6 = (G[f"S{i}"] for i in range(1, 7))
    mb, Ib, Kc, KL, Kb, Bb = p.m_b, p.I_b, p.K_c, p.K_L, p.K_b, p.B_b
    kh2 = p.k**2 * p.h**2
    r = Kb / Bb
    X = S1 / mb + g5**2 * rho_m * rho_bc
    c7 = 1.0
    c6 = g5 * S3 + S5 + r
    c5 = r * (g5 * S3 + S5) + g5 * S3 * S5 + S1 / mb + S2 / Ib + g5**2 * rho_m * rho_bc
    c4 = ((r + S5) * X + g5 * S3 * (S2 / Ib + S5 * r) + g5 * rho_m * S4 / mb
          + 4 * KL * kh2 * Kb / (Ib * Bb))
    c3 = ((S5 * r + S2 / Ib) * X + (S4 * g5 * rho_m / mb) * (S5 + r)
          + g5 * (S6 + 4 * KL * kh2 * S3 * Kb / (Ib * Bb)) + 4 * rho_m * Kc * KL / mb**2)
    c2 = (g5 * S6 * (r + g5 * rho_m * rho_bc) + (4 * Kc * KL * rho_m / mb**2) * (S5 + r)
          + (g5 * rho_m * S4 / mb) * (S2 / Ib + S5 * r) + (4 * KL * kh2 * Kb / (Ib * Bb)) * X)
    c1 = (g5 * S6 * rho_m * (Kc / mb + g5 * rho_bc * r)
          + (4 * rho_m * KL / (mb * Ib)) * (S2 * Kc / mb + g5 * kh2 * S4 * r)
          + 4 * rho_m * Kc * KL * S5 * Kb / (mb**2 * Bb))
    c0 = (rho_m * Kc * Kb / Bb) * (g5 * S6 / mb + (4 * KL * p.k * p.h / mb) ** 2 / Ib)
    return [c7, c6, c5, c4, c3, c2, c1, c0]
