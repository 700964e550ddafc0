"""A design is a value: its controller, the problem it solved, how, and what it achieved."""
from __future__ import annotations

from dataclasses import dataclass, field

import control as ct


#: What :meth:`Design.facts` says of a synthesis, per method: 'design_model' its H2 cost and
#: ‖T_zw‖∞ re-computed on the design model, 'gamma' the H∞ γ of the solver against the
#: re-computed norm, 'spec' the loop-shaping margin spec, 'targets' the tuning targets of a
#: fixed whole-range law, 'lpv' the LPV γ and the numpy re-check of its vertex LMIs,
#: 'pure_rolling' a steering law's steady curving against r₀h/α re-checked on the closed loop.  Every
#: synthesis also says its solver, design speed, order reduction and note.
FACTS = {"lqr": ("design_model",), "lqg": ("design_model",), "h2": ("design_model",),
         "hinf": ("design_model", "gamma"), "loop_shaping": ("spec",), "fixed": ("targets",),
         "scheduled": ("lpv",), "steering": ("pure_rolling",)}


@dataclass(frozen=True, eq=False)
class Design:
    """The result of a design routine.

    Attributes
    ----------
    controller : control.StateSpace
        Inputs named after the plant's sensors, outputs after its actuators, u = K y (no
        hidden sign) — it closes with the plant by name, like
        :func:`controllers.relative_steering_controller`.  For a full-state design
        (``implementable = False``) the inputs are the design plant's states.
    method : str
        'loop_shaping', 'lqr', 'lqg', 'h2', 'hinf', 'file', ...
    problem : DesignProblem or None
    info : dict
        Weights, norms achieved (each re-checked by a second computation, with both
        numbers), solver and status.
    implementable : bool
        False for a bound (full state, including the rail ahead): it is not a controller a
        vehicle can carry and is scored on its design model only.
    """

    controller: ct.StateSpace
    method: str
    problem: object = None
    info: dict = field(default_factory=dict)
    implementable: bool = True
    name: str = ""

    def __post_init__(self):
        if not self.name:
            object.__setattr__(self, "name", self.method)

    def __reduce__(self):
        # python-control's StateSpace does not pickle (#1162): the controller travels as plain
        # data (controllers.plain), the problem by its arguments; a synthesis can be a task
        from ..plain import maybe_plain
        return (_design_from_plain, (maybe_plain(self.controller), self.method, self.problem, self.info,
                                     self.implementable, self.name))

    @property
    def speed_m_s(self):
        """The design speed, m/s (None for a law without a design problem)."""
        return None if self.problem is None else self.problem.speed

    def facts(self) -> list:
        """The design's re-checked facts as short phrases (for a report or a terminal): what
        is said follows the design's ``method`` (:data:`FACTS`); a law loaded from a file
        (no design problem) says only its solver line and note."""
        i, out = self.info, []
        g = lambda x, sig=6: "—" if x is None else f"{x:.{sig}g}"
        out.append(f"solver {i.get('solver', '—')} ({i.get('status', '—')})")
        if self.speed_m_s:
            out.append(f"design speed {self.speed_m_s / 0.44704:.0f} mph ({self.speed_m_s:.4g} m/s)")
        from ..scheduled import ScheduledController
        # a synthesis has its design problem (an LPV one: its vertex controllers); a law read
        # from a file has neither, whatever method its file names
        synthesised = (self.problem is not None or (self.method == "scheduled"
                                                    and isinstance(self.controller, ScheduledController))
                       or (self.method == "steering" and "pure_rolling" in i))
        says = FACTS.get(self.method, ()) if synthesised else ()
        red = i.get("reduction") if synthesised else None          # any synthesis may be reduced
        this = f"this {self.controller.nstates}-state controller's" if red else "this controller's"
        if "design_model" in says and i.get("h2_norm"):            # none when the design model is unstable
            h = i["h2_norm"]
            out.append(f"{this} H2 cost on the design model {g(h['lyapunov'])} (Lyapunov) / "
                       f"{g(h['frequency_integration'])} (frequency integration)")
        if "design_model" in says and i.get("hinf_norm"):
            h = i["hinf_norm"]
            out.append(f"{this} ‖T_zw‖∞ on the design model {g(h['slicot_ab13dd'])} (AB13DD) / "
                       f"{g(h.get('frequency_sweep'))} (sweep)")
        if "gamma" in says:
            r = i["gamma_recomputed"]
            full = f"the full-order ({red['full_order']}-state) synthesis" if red else "the synthesis"
            out.append(f"{full}: γ = {g(i['gamma_solver'], 5)} (solver), ‖T_zw‖∞ = {g(r['slicot_ab13dd'])} "
                       f"(AB13DD) / {g(r['frequency_sweep'])} (sweep)")
        if red:
            r = red
            inf = (f", ‖T_zw‖∞ {g(r['hinf_full'])} → {g(r['hinf_reduced'])}" if r.get("hinf_full") is not None
                   else "")
            out.append(f"reduced {r['full_order']} → {r['order']} states (H2 {g(r['h2_full'])} → "
                       f"{g(r['h2_reduced'])}{inf}; {r.get('criteria', 'H2 cost within tolerance')} "
                       f"{r['tolerance']:g})")
        if synthesised and self.method in ("lqg", "h2", "hinf") and i.get("washout_hz"):     # wash_out's
            out.append(f"sensor wash-out s/(s + ω) at {g(i['washout_hz'], 3)} Hz on every input (steady curving "
                       "kept at the passive vehicle's): 'this controller's' H2 cost and ‖T_zw‖∞ above are the "
                       "washed law's, the synthesis's γ and the reduction's norms the law's before it")
        if "spec" in says:
            out.append(f"{i['spec']}: {'met' if i['spec_met'] else 'NOT met'} (slack {g(i['spec_slack'], 3)} dB/deg)")
        if "targets" in says:
            missed = [k for k, t in i["targets"].items() if not t["met"]]
            out.append("tuning targets all met" if not missed else "tuning targets NOT met: " + ", ".join(missed))
        if "lpv" in says:
            out.append(f"LPV γ = {g(i['gamma'], 4)}; vertex LMIs re-checked in numpy (largest eigenvalue "
                       f"{g(max(i['lmi_recheck_vertex_max_eig_relative']), 3)}, relative)")
            if i.get("trim", 1.0) != 1.0:
                out.append(f"implemented output trimmed × {i['trim']:g}: γ and the synthesis's Lyapunov matrix "
                           "are for the untrimmed law and are not claimed for this one (its certificate is "
                           "workbench.certify's)")
        if "pure_rolling" in says:
            pr = i["pure_rolling"]
            out.append(f"steering path on {i['base']!r} (steer {g(i['steer_hz'], 3)} Hz, separation "
                       f"{g(i['separate_hz'], 3)} Hz of {', '.join(i['separate']) or 'nothing'}"
                       + (f"; base output × {i['trim']:g}" if i.get("trim", 1.0) != 1.0 else "")
                       + "): steady y_b·R = r₀h/α "
                       f"= {g(pr['target_yR_m2'], 4)} m² on every truck at {len(pr['speeds_m_s'])} speeds "
                       f"{g(min(pr['speeds_m_s']), 3)}–{g(max(pr['speeds_m_s']), 4)} m/s, re-checked on the closed "
                       f"loop (worst departure {g(pr['worst_departure'], 2)})")
        if i.get("note"):
            out.append(i["note"])
        return out

    def to_dict(self) -> dict:
        """The design as plain data: method, name, design speed (m/s), the controller's signals and size, and ``info``."""
        K = self.controller
        return {"name": self.name, "method": self.method, "implementable": self.implementable,
                "states": K.nstates, "inputs": list(K.input_labels), "outputs": list(K.output_labels),
                "speed_m_s": self.speed_m_s,
                "problem": None if self.problem is None else self.problem.to_dict(), "info": self.info}

    def save(self, path):
        """Write the controller to ``.mat`` (MATLAB) or ``.npz`` (see :mod:`controllers.io`);
        a speed-scheduled controller as its two vertex files ``<stem>-vertex1`` (low speed,
        θ = 1/V large) and ``-vertex2``, each with ``theta`` and ``schedule``; returns the path
        or the list of paths."""
        from pathlib import Path

        from ..io import save_controller
        from plants import ModelError
        if Path(path).is_dir():
            raise ModelError(f"{path}: is a directory; give a file name in it, e.g. {Path(path) / (self.method + '.mat')}")
        cfg = self.problem.config if self.problem is not None else dict(self.info.get("vehicle") or {})
        return save_controller(path, self.controller, method=self.method, speed_m_s=self.speed_m_s, **cfg)


def _design_from_plain(controller, method, problem, info, implementable, name):
    from ..plain import from_maybe_plain
    return Design(from_maybe_plain(controller), method, problem, info, implementable, name)
