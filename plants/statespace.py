"""python-control state space of a plant, with Padé-approximated delays.

Construction
------------
1. The vehicle's first-order form ẋ = A x + B_w w + B_ẇ ẇ + B_u u
   (:mod:`plants.realization`).
2. A rail subsystem produces the axle inputs from the single rail input: the
   distinct axle offsets are sorted and joined by a chain of Padé delay
   sections (:mod:`plants.delays`), each axle a tap: w = C_r x_r + D_r y_rf.
3. The ẇ term is removed exactly by the change of state variable
   x̃ = x − B_ẇ w (the vehicle states B_ẇ touches carry the suffix ``_shift``):
   dx̃/dt = A x̃ + (A B_ẇ + B_w) w + B_u u, proper in y_rf and free of the
   derivative of the delay chain.  An output that still needs ẇ (e.g. a truck
   acceleration, whose creep force acts directly on the rail velocity) cannot
   be realised from y_rf: asking for it is an error; build with
   ``rail_input='v_rf'`` (rail lateral velocity, an integrator added) to get it.
4. The Padé states are scaled by one power of two σ (exact in floating point)
   so that the coupling block σ (A B_ẇ + B_w) C_r is of the size of the vehicle
   block A (:func:`chain_scale`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np

from . import delays
from .delays import auto_order, cascade, pade_delay
from .errors import ModelError, SignalError
from .realization import first_order
from plants.numerics.reduction import balanced_realization, balanced_truncation, error_bound, truncate

_TOL = 1e-12


def rail_chain(offsets, speed, pade_order, omega_max):
    """State space of the axle taps: w = C x + D u, ẋ = A x + B u (u = rail position).

    Returns (A, B, C, D, state_names, orders), one Padé block per gap between
    consecutive distinct axle offsets.  The chain is the balanced cascade of
    :func:`plants.delays.pade_delay` (Gramians I), unscaled.  The total order is
    checked against :data:`plants.delays.MAX_PADE_ORDER` before anything is built.
    """
    offsets = np.asarray(offsets, dtype=float)
    uniq = np.unique(offsets)
    taus = np.diff(uniq) / speed
    orders = [auto_order(t, omega_max) if pade_order is None else pade_order for t in taus]
    if any(not isinstance(o, (int, np.integer)) or o < 0 for o in orders):
        raise ModelError(f"pade_order = {pade_order!r}: expected an integer >= 0 or None")
    orders = [int(o) for o in orders]
    delays.check_order(sum(orders), what=f"total Padé order {orders}, sum")
    blocks, names = [], []
    for gap_i, (tau, order) in enumerate(zip(taus, orders)):
        blocks.append(pade_delay(tau, order))
        names += [f"pade{gap_i + 1}_{k + 1}" for k in range(blocks[-1][0].shape[0])]
    nr = len(names)
    A, B, _, _, taps = cascade(blocks, taps=True)
    C = np.zeros((len(offsets), nr))
    D = np.zeros((len(offsets), 1))
    for j, x in enumerate(offsets):
        c, d = taps[int(np.searchsorted(uniq, x))]
        C[j], D[j] = c[0], d[0]
    return A, B, C, D, names, orders


def chain_scale(A_vehicle, coupling) -> float:
    """The power of two σ that brings ‖σ·coupling‖₂ to ‖A_vehicle‖₂ (within √2).

    Scaling the Padé states x_r = σ z multiplies their coupling into the vehicle
    rows and their output columns by σ, divides their input rows by σ and leaves
    the chain's own block unchanged; a power of two makes it exact.  1 when there
    is no coupling (no delay states).
    """
    nc = np.linalg.norm(coupling, 2) if coupling.size else 0.0
    if nc == 0.0:
        return 1.0
    return 2.0 ** round(math.log2(np.linalg.norm(A_vehicle, 2) / nc))


@dataclass(frozen=True, eq=False)
class Realization:
    """A plant's state space with the facts of its construction (:func:`realize`).

    Kept beside the ``control.StateSpace``, not as attributes on it: any python-control
    operation on ``system`` (``feedback``, ``series``, indexing, ``ss(...)``) returns a new
    object without them, so readers take them from here.

    Attributes
    ----------
    system : control.StateSpace
        What :func:`to_statespace` returns.
    pade_orders : tuple of int
        Padé order of each delay block (one per gap between distinct axle offsets).
    dropped_outputs : tuple of str
        Default outputs left out because they respond directly to the rail velocity.
    vehicle_states : int
        Number of leading vehicle states (0 for a balanced truncation).
    pade_scale : float
        The power of two σ scaling the Padé states (:func:`chain_scale`).
    hankel_singular_values, error_bound, order, full_order, n_unstable
        Of the balanced truncation when ``reduced_order`` was given (else None; see
        :func:`plants.numerics.reduction.balanced_truncation`).
    """

    system: ct.StateSpace
    pade_orders: tuple
    dropped_outputs: tuple
    vehicle_states: int
    pade_scale: float
    hankel_singular_values: np.ndarray | None = None
    error_bound: float | None = None
    order: int | None = None
    full_order: int | None = None
    n_unstable: int | None = None


def to_statespace(plant, pade_order=None, outputs=None, inputs=None, *,
                  bandwidth_hz: float = 30.0, rail_input: str = "y_rf", reduced_order=None) -> ct.StateSpace:
    """State space of ``plant`` as a ``control.StateSpace``: ``realize(...).system``.

    The facts of the construction (Padé orders, dropped outputs, number of vehicle
    states, Padé scale, and a truncation's Hankel singular values and error bound) are
    in the :class:`Realization` that :func:`realize` returns, not on the StateSpace.
    """
    return realize(plant, pade_order=pade_order, outputs=outputs, inputs=inputs,
                   bandwidth_hz=bandwidth_hz, rail_input=rail_input, reduced_order=reduced_order).system


def realize(plant, pade_order=None, outputs=None, inputs=None, *,
            bandwidth_hz: float = 30.0, rail_input: str = "y_rf", reduced_order=None) -> Realization:
    """State space of ``plant`` with the facts of its construction (a :class:`Realization`).

    The equations of motion (Jeffcoat's, assembled from Eqs. 3.3.1–3.5.18) with the
    axle delays of Eqs. 3.6.1–3.6.2 (y_rb = y_rf·Δ[τ]) as Padé sections.

    Parameters
    ----------
    pade_order : int or None
        Padé order of every delay block; ``None`` chooses, per block, the order
        that keeps that delay accurate to about 1e-3 up to ``bandwidth_hz``
        (:func:`plants.delays.auto_order`).  ``0`` drops the delays (τ → 0).
        A total above :data:`plants.delays.MAX_PADE_ORDER` is refused.
    outputs : list of str or Output, optional
        Default: every named output realisable from ``rail_input``; the ones left out
        (they respond directly to the rail velocity) are listed in the returned
        realization's ``dropped_outputs``.
    inputs : list of str, optional
        Subset of ``['y_rf' (or 'v_rf'), 'F_bc…', 'T_bc…']``; default all.
    bandwidth_hz : float
        Band (Hz) over which the default Padé orders follow the exact delays.
    rail_input : {'y_rf', 'v_rf'}
        Rail centreline position (m) at the leading axle, or its rate (m/s).
    reduced_order : int, optional
        Return the balanced truncation of this order instead
        (:func:`plants.numerics.reduction.balanced_truncation`): poles with Re ≥
        −``plants.numerics.reduction.STABILITY_MARGIN`` (1e-6 rad/s; e.g. the ``v_rf``
        integrator) are kept exactly, the stable part is
        truncated; the realization carries ``hankel_singular_values``, ``error_bound``
        (2·Σ discarded σ, an H∞ bound against this full system, in each output's
        unit per input unit), ``order`` and ``full_order``; ``vehicle_states`` is 0.

    Returns
    -------
    Realization
        ``.system`` (control.StateSpace), states: the vehicle's (SI; ``_shift`` ones are
        x − B_ẇ w), then the Padé states ``padeK_J`` (block K, scaled by the power of two
        ``pade_scale``; with ``v_rf`` the rail position ``y_rf`` first); ``pade_orders``,
        ``dropped_outputs``, ``vehicle_states`` (number of leading vehicle states),
        ``pade_scale``.

    Notes
    -----
    A is block upper triangular [[A_vehicle, coupling], [0, A_chain]], so
    ``numpy.linalg.eigvals(system.A)`` returns the vehicle poles to ~1e-14
    (:meth:`plants.Plant.poles`), but **not** the Padé poles: a long all-pass
    cascade is intrinsically non-normal (``pade_delay(0.34, 56)`` alone, entries
    below 900, gives its poles from ``eigvals`` with tens of per cent error).
    Take delay poles from :func:`plants.delays.pade_delay`'s construction, never
    from eig(A).  python-control's ``hankel_singular_values`` (square roots of
    eig(Wc·Wo)) turns NaN on these 50–170-state systems; use ``reduced_order``.
    """
    if rail_input not in ("y_rf", "v_rf"):
        raise ModelError(f"rail_input={rail_input!r}: expected 'y_rf' or 'v_rf'")
    if not (bandwidth_hz > 0 and math.isfinite(bandwidth_hz)):
        raise ModelError(f"bandwidth_hz = {bandwidth_hz!r}: must be finite and > 0")
    m = plant.model
    fo = first_order(m, plant.speed)
    Ar, Br, Cw, Dw, Cwd, Dwd, rnames, orders, pade = _rail_subsystem(
        m.axle_offsets, plant.speed, pade_order, bandwidth_hz, rail_input)
    A, B_r, B_u, Cw, Cwd, sigma = _coupled_blocks(fo, Ar, Br, Cw, Dw, Cwd, pade)
    C, D_r, D_u, names, dropped = _output_rows(plant, fo, outputs, rail_input, Cw, Dw, Cwd, Dwd,
                                               A.shape[0], B_u.shape[1])
    chosen, sel = _input_selection(inputs, [rail_input] + list(m.actuators))
    B_all = np.hstack([B_r, B_u])
    D_all = np.hstack([D_r, D_u])
    shifted = np.any(fo.Bwd != 0, axis=1)
    state_names = [n + "_shift" if shifted[k] else n for k, n in enumerate(fo.state_names)] + rnames
    c = m.config
    sys = ct.ss(A, B_all[:, sel], C, D_all[:, sel], inputs=chosen, outputs=names,
                states=state_names,
                name=f"{c['carbody']}_{c['truck']}_{c['yaw_secondary']}_{plant.speed * 1000:.0f}mm_per_s")
    nx = fo.A.shape[0]
    if reduced_order is None:
        return Realization(sys, tuple(orders), tuple(dropped), nx, sigma)
    red = balanced_truncation(sys, reduced_order)
    return Realization(red, tuple(orders), tuple(dropped), 0, sigma, red.hankel_singular_values,
                       red.error_bound, red.order, red.full_order, red.n_unstable)


def _rail_subsystem(offsets, speed, pade_order, bandwidth_hz, rail_input):
    """Step 2: the axle taps w = C_r x_r + D_r·input and their rates ẇ = Cwd x_r + Dwd·input
    (+ D_r·d(input)/dt), driven by ``y_rf`` or, through the integrator state y_rf, by
    ``v_rf``.  Returns (Ar, Br, Cw, Dw, Cwd, Dwd, state names, Padé orders, the slice of
    the Padé states)."""
    Ar, Br, Cw, Dw, rnames, orders = rail_chain(offsets, speed, pade_order, 2 * math.pi * bandwidth_hz)
    Cwd, Dwd = Cw @ Ar, Cw @ Br            # ẇ = Cwd x_r + Dwd y_rf + Dw ẏ_rf
    pade = slice(0, None)
    if rail_input == "v_rf":
        # integrator r = ∫v drives the chain: w = [Dw, Cw][r; xr],
        # ẇ = Cw Ar xr + Cw Br r + Dw v — no derivative of the input remains
        nr = Ar.shape[0]
        Cw, Cwd, Dwd = np.hstack([Dw, Cw]), np.hstack([Dwd, Cwd]), Dw
        Dw = np.zeros_like(Dw)
        Ar = np.block([[np.zeros((1, 1)), np.zeros((1, nr))], [Br, Ar]])
        Br = np.vstack([np.ones((1, 1)), np.zeros((nr, 1))])
        rnames = ["y_rf"] + rnames
        pade = slice(1, None)
    return Ar, Br, Cw, Dw, Cwd, Dwd, rnames, orders, pade


def _coupled_blocks(fo, Ar, Br, Cw, Dw, Cwd, pade):
    """Steps 3–4: ẇ removed by x̃ = x − B_ẇ w, the Padé states scaled by σ
    (:func:`chain_scale`); returns (A, B_r, B_u, scaled Cw, scaled Cwd, σ)."""
    E = fo.A @ fo.Bwd + fo.Bw                   # dx̃/dt = A x̃ + E w + Bu u,  x̃ = x − Bwd w
    s = np.ones(Ar.shape[0])
    s[pade] = sigma = chain_scale(fo.A, E @ Cw[:, pade])
    Ar, Br, Cw, Cwd = Ar * s / s[:, None], Br / s[:, None], Cw * s, Cwd * s
    nx, nr = fo.A.shape[0], Ar.shape[0]
    A = np.block([[fo.A, E @ Cw], [np.zeros((nr, nx)), Ar]])
    B_r = np.vstack([E @ Dw, Br])
    B_u = np.vstack([fo.Bu, np.zeros((nr, fo.Bu.shape[1]))])
    return A, B_r, B_u, Cw, Cwd, sigma


def _output_rows(plant, fo, outputs, rail_input, Cw, Dw, Cwd, Dwd, n_states, n_u):
    """The output rows (C, D_r, D_u, names, dropped): x = x̃ + B_ẇ w; an output with a direct
    dependence on ẇ is improper from ``y_rf`` (dropped from the default set, else an error)."""
    m = plant.model
    all_outs = list(m.outputs) if outputs is None else (
        [outputs] if isinstance(outputs, str) else list(outputs))
    rows_C, rows_Dr, rows_Du, names, dropped = [], [], [], [], []
    for name in all_outs:
        o = plant.output(name)
        Cy = o.q_row @ fo.Cq + o.v_row @ fo.Cv + o.a_row @ fo.Ca
        Dyw = Cy @ fo.Bwd + o.a_row @ fo.Da_w + o.w_row          # x = x̃ + Bwd w
        Dywd = o.a_row @ fo.Da_wd
        Dyu = o.a_row @ fo.Da_u
        # any direct dependence on ẇ is improper in y_rf (test Dywd itself: with an
        # odd Padé order the front and delayed rear terms can cancel in Dywd @ Dw)
        improper = rail_input == "y_rf" and np.abs(Dywd).max() > _TOL * max(np.abs(fo.Da_wd).max(), 1e-300)
        if improper:
            if outputs is None:
                dropped.append(o.name)                    # left out of the default set
                continue
            raise ModelError(
                f"output {o.name!r} responds directly to the rail velocity dy_rf/dt, so it has no "
                f"proper state space from input 'y_rf'; use rail_input='v_rf'"
            )
        rows_C.append(np.concatenate([Cy, Dyw @ Cw + Dywd @ Cwd]))
        rows_Dr.append(Dyw @ Dw + Dywd @ Dwd)
        rows_Du.append(Dyu)
        names.append(o.name)
    C = np.array(rows_C).reshape(len(names), n_states)
    D_r = np.array(rows_Dr).reshape(len(names), 1)
    D_u = np.array(rows_Du).reshape(len(names), n_u)
    return C, D_r, D_u, names, dropped


def _input_selection(inputs, in_names):
    """The inputs asked for (default all) and their columns among ``in_names``."""
    chosen = in_names if inputs is None else ([inputs] if isinstance(inputs, str) else list(inputs))
    for i in chosen:
        if i not in in_names:
            raise SignalError(f"unknown input {i!r}; expected some of {in_names}")
    return chosen, [in_names.index(i) for i in chosen]


def _band_omega(band_hz, n_freq) -> np.ndarray:
    lo, hi = (float(b) for b in band_hz)
    if not (0 < lo < hi and math.isfinite(hi)):
        raise ModelError(f"band_hz = {band_hz!r}: expected (low, high) in Hz with 0 < low < high")
    if not (isinstance(n_freq, (int, np.integer)) and n_freq >= 2):
        raise ModelError(f"n_freq = {n_freq!r}: expected an integer >= 2")
    return 2 * np.pi * np.logspace(math.log10(lo), math.log10(hi), n_freq)


def exact_response(plant, omega, outputs, inputs) -> np.ndarray:
    """Exact-delay response H[i_out, i_in, i_ω] with the state space's inputs (``v_rf`` = s·``y_rf``)."""
    ins = ["y_rf" if i == "v_rf" else i for i in inputs]
    H = plant.frequency_response(omega, outputs=outputs, inputs=ins).data
    for k, i in enumerate(inputs):
        if i == "v_rf":
            H[:, k] /= 1j * omega
    return H


def ss_response(sys, omega) -> np.ndarray:
    """Complex response H[i_out, i_in, i_ω] of a ``control.StateSpace`` (all its inputs and outputs)."""
    H = np.asarray(sys.frequency_response(omega).complex)
    return H.reshape(sys.noutputs, sys.ninputs, len(omega))


def _worst(H, exact, scale) -> float:
    """max |H − exact| / scale; ``scale`` 'point' (|exact| per point), 'peak' (each
    channel's max |exact| over the band) or 'absolute' (1)."""
    err = np.abs(H - exact)
    if scale == "absolute":
        return float(np.max(err))
    mag = np.abs(exact) if scale == "point" else np.abs(exact).max(axis=-1, keepdims=True)
    if not np.all(mag > 0):
        raise ModelError("the exact response vanishes in the band, so a relative error is "
                         "undefined there; expected outputs with a nonzero response, or absolute=True")
    return float(np.max(err / mag))


def _carbody_accelerations(plant):
    return [o for o in ("a_c", "a_c1", "a_c2") if o in plant.outputs]


def pade_error(plant, pade_order=None, outputs=None, band_hz=(0.1, 30.0), n_freq=600,
               bandwidth_hz=None):
    """Worst relative error of the Padé state space against the exact-delay response.

    max over ``band_hz`` (log-spaced, ``n_freq`` points) and over ``outputs``
    (default: the carbody accelerations) of |G_ss(jω) − G(jω)| / |G(jω)|, input y_rf.
    """
    outputs = _carbody_accelerations(plant) if outputs is None else list(outputs)
    bw = band_hz[1] if bandwidth_hz is None else bandwidth_hz
    w = _band_omega(band_hz, n_freq)
    sys = to_statespace(plant, pade_order=pade_order, outputs=outputs, inputs=["y_rf"],
                        bandwidth_hz=bw)
    return _worst(ss_response(sys, w), exact_response(plant, w, outputs, ["y_rf"]), "point")


@dataclass(frozen=True)
class ReducedOrder:
    """The order :func:`reduced_order_for` picked, with the reduced system.

    ``error`` is the worst error of ``system`` against the exact-delay response
    over ``band_hz`` (|ΔG| relative to each channel's peak |G| over the band, or
    absolute in each output's unit per input unit when ``absolute``); ``full_error`` the same for the unreduced
    Padé system; ``error_bound`` the a-priori H∞ bound of system − full system.
    """

    order: int
    error: float
    full_error: float
    error_bound: float
    full_order: int
    tol: float
    absolute: bool
    band_hz: tuple
    system: object

    def to_dict(self) -> dict:
        return {"order": self.order, "error": self.error, "full_error": self.full_error,
                "error_bound": self.error_bound, "full_order": self.full_order, "tol": self.tol,
                "absolute": self.absolute, "band_hz": list(self.band_hz),
                "outputs": list(self.system.output_labels), "inputs": list(self.system.input_labels),
                "hankel_singular_values": self.system.hankel_singular_values.tolist()}


def reduced_order_for(plant, tol, band_hz=(0.1, 30.0), outputs=None, inputs=None, *,
                      absolute: bool = False, n_freq: int = 600, pade_order=None,
                      bandwidth_hz=None, rail_input: str = "y_rf") -> ReducedOrder:
    """Smallest balanced-truncation order whose response stays within ``tol`` of the exact delays.

    The full state space (``pade_order``, ``bandwidth_hz`` — default the band's
    upper edge — and ``rail_input`` as in :func:`to_statespace`) is balanced once.
    The answer is the smallest order k such that every truncation of order
    k … full meets ``tol``: orders whose a-priori bound 2·Σσ fits in half the
    room the full system leaves below ``tol`` meet it by the bound; below the
    smallest of those the orders are tried downwards until one misses (the
    truncation error is not monotone in the order, so a lower, isolated order that
    happens to meet ``tol`` is not sought).  The error is the worst
    over ``band_hz`` (``n_freq`` log-spaced points) and over all channels of
    |G_k(jω) − G(jω)|, divided by the channel's largest |G| over the band unless
    ``absolute`` (then ``tol`` is in each output's unit per input unit).  (Not by
    |G(jω)| point by point as :func:`pade_error`: the truncation error is an
    absolute, H∞ one, and the RPB's responses have in-band notches where it would
    be unbounded.)

    Parameters
    ----------
    tol : float
        Error to meet, > 0.
    outputs, inputs : list of str, optional
        Default: the carbody accelerations, and the rail input alone.

    Raises
    ------
    ModelError
        If the full Padé system itself misses ``tol`` over the band (raise
        ``bandwidth_hz`` or ``pade_order``).
    """
    if not (tol > 0 and math.isfinite(tol)):
        raise ModelError(f"tol = {tol!r}: expected a finite error > 0")
    outputs = _carbody_accelerations(plant) if outputs is None else list(outputs)
    inputs = [rail_input] if inputs is None else list(inputs)
    w = _band_omega(band_hz, n_freq)
    bw = float(band_hz[1]) if bandwidth_hz is None else bandwidth_hz
    full = to_statespace(plant, pade_order=pade_order, outputs=outputs, inputs=inputs,
                         bandwidth_hz=bw, rail_input=rail_input)
    exact = exact_response(plant, w, outputs, inputs)
    Hfull = ss_response(full, w)
    scale = "absolute" if absolute else "peak"
    full_error = _worst(Hfull, exact, scale)
    if full_error > tol:
        raise ModelError(
            f"tol = {tol:g}: the unreduced Padé system ({full.nstates} states, bandwidth_hz = {bw:g}) "
            f"already errs by {full_error:.3g} over band_hz = {tuple(band_hz)}; expected tol >= that "
            "(raise bandwidth_hz or pade_order)")
    bal = balanced_realization(full)
    n_bal, n_unstable = bal.A.shape[0], bal.n_unstable

    def error_of(k):
        return _worst(ss_response(ct.ss(*truncate(bal, k)), w), exact, scale)

    # orders whose a-priori bound fits in half the room the full system leaves meet
    # tol without being tried; start below the smallest of them
    ref = 1.0 if absolute else np.abs(exact).max(axis=-1, keepdims=True)
    room = -float(np.max(np.abs(Hfull - exact) - tol * ref))
    order = next(k for k in range(n_unstable, n_bal + 1)
                 if k == n_bal or error_bound(bal.hsv, n_unstable, k) <= room / 2)
    best = error_of(order)
    while best > tol and order < n_bal:            # rounding: step up until it meets
        order += 1
        best = error_of(order)
    if best > tol:
        raise ModelError(f"tol = {tol:g}: the balanced realisation itself errs by {best:.3g} "
                         f"(rounding; the original {full_error:.3g}); expected a larger tol")
    while order > n_unstable:
        err = error_of(order - 1)
        if err > tol:
            break
        order, best = order - 1, err
    red = balanced_truncation(full, order, balanced=bal)
    return ReducedOrder(order, best, full_error, red.error_bound, full.nstates, float(tol),
                        bool(absolute), tuple(band_hz), red)
