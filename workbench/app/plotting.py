"""Views of analysis results (matplotlib).  Each function draws one result object and
returns the ``Figure``; nothing here computes physics.  Importing this module is the
only way the workbench touches matplotlib (Agg backend, no screen needed)."""
from __future__ import annotations

import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import FuncFormatter, NullFormatter  # noqa: E402

from plants.units import FT, INCH, MPH  # noqa: E402


def _layout(fig, *, wide=False):
    """Fixed margins (matplotlib's tight_layout costs a full extra draw per figure, which
    dominated the report's run time)."""
    if wide:
        fig.subplots_adjust(left=0.075, right=0.99, bottom=0.15, top=0.86, wspace=0.33)
    else:
        fig.subplots_adjust(left=0.14, right=0.97, bottom=0.12, top=0.91)


def _plain_log_labels(*axes):
    """Plain tick labels on log axes (mathtext labels are slow to render)."""
    for ax in axes:
        for axis, scale in ((ax.xaxis, ax.get_xscale()), (ax.yaxis, ax.get_yscale())):
            if scale == "log":
                axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
                axis.set_minor_formatter(NullFormatter())


def plot_asd(asd, *, goals=(), asymptotes=True, title=None):
    """Carbody ASD (g²/Hz) against frequency (Hz), one curve per speed, with LFA, HFE
    (Eqs. 4.2.2, 4.2.6) and any ride goals (with their provenance in the legend)."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    unstable = []
    for i, v in enumerate(asd.speeds):
        if not asd.stable[i]:                       # no stationary response: nothing to draw
            unstable.append(Line2D([], [], ls="none", label=f"{v / MPH:.0f} mph: {asd.status[i]}"))
            continue
        line, = ax.loglog(asd.frequency_hz, asd.psd[i], label=f"{v / MPH:.0f} mph")
        if asymptotes:
            ax.loglog(asd.frequency_hz, asd.lfa[i], ":", color=line.get_color(), lw=0.8)
            ax.loglog(asd.frequency_hz, asd.hfe[i], "--", color=line.get_color(), lw=0.8)
    for g in goals:
        ax.loglog(g.frequency_hz, g.psd_g2_per_hz, "k-", lw=1.5, label=f"goal: {g.name} ({g.provenance})")
    if asymptotes and any(asd.stable):
        unstable = [Line2D([], [], color="0.3", ls=":", lw=0.8, label="LFA, low-frequency asymptote (Eq. 4.2.2)"),
                    Line2D([], [], color="0.3", ls="--", lw=0.8, label="HFE, high-frequency envelope (Eq. 4.2.6)")
                    ] + unstable
    shown = asd.psd[np.isfinite(asd.psd) & (asd.psd > 0)]
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(asd.frequency_hz[0], asd.frequency_hz[-1])
    ax.set_ylim(*((shown.min() / 3, shown.max() * 10) if shown.size else (1e-12, 1.0)))
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"lateral acceleration PSD at {asd.location} [g²/Hz]")
    ax.set_title(title or f"Carbody ASD ({asd.approximation}); dotted LFA, dashed HFE")
    _plain_log_labels(ax)
    ax.grid(True, lw=0.3)
    ax.legend(handles=ax.get_legend_handles_labels()[0] + unstable, fontsize=7)
    _layout(fig)
    return fig


#: speeds marked along the branches of a root locus against speed (mph)
SPEED_MARKS_MPH = (50, 100, 150, 200)


def _wrapped(title, width=62):
    """A title broken into lines that fit the figure (long design names were clipped)."""
    return "\n".join(textwrap.wrap(title, width)) if title else title


def _mark_values(rl):
    """(values, labels) marked along each highlighted branch: 50/100/150/200 mph on a locus
    against speed, else five evenly spaced parameter values."""
    if rl.param == "speed":
        lo, hi = rl.values[0], rl.values[-1]
        v = [m * MPH for m in SPEED_MARKS_MPH if lo <= m * MPH <= hi]
        return v, [f"{m:g}" for m in SPEED_MARKS_MPH if lo <= m * MPH <= hi]
    v = np.linspace(rl.values[0], rl.values[-1], 5)
    return list(v), [f"{x:.3g}" for x in v]


def plot_root_locus(rl, *, title=None, mark=None, frame=None):
    """Branches of a :class:`~workbench.RootLocus` in the s-plane; start (o) and end (x)
    of each branch.  ``mark`` highlights branches: a list of indices (labelled by
    ``rl.labels``) or a dict {index: label}; branches sharing a label share a colour and
    one legend entry.  Along each highlighted branch, dots mark 50/100/150/200 mph (a
    locus against speed) or five parameter values, each labelled.  ``frame`` (rad/s)
    limits the view to |Re s|, |Im s| ≲ frame (the hunting region) instead of the fast
    real creep poles."""
    fig, ax = plt.subplots(figsize=(6.5, 5.5))
    marks = mark if isinstance(mark, dict) else {b: rl.labels[b] for b in (mark or [])}
    colours = {lab: f"C{k}" for k, lab in enumerate(dict.fromkeys(marks.values()))}
    at, at_txt = _mark_values(rl)
    for b in range(rl.poles.shape[1]):
        p = rl.poles[:, b]
        if frame is None and np.all(np.abs(p) > 80) and np.all(np.abs(p.imag) < 1e-6):
            continue                                      # fast real creep poles: off scale
        hl = b in marks
        colour = colours[marks[b]] if hl else "0.6"
        ax.plot(p.real, p.imag, lw=2.0 if hl else 0.8, color=colour, zorder=3 if hl else 1)
        ax.plot(p.real[0], p.imag[0], "o", color=colour, ms=4)
        ax.plot(p.real[-1], p.imag[-1], "x", color=colour, ms=5)
        if hl and at:
            twin = [c for c in marks if marks[c] == marks[b]].index(b)       # branches sharing a label
            re_, im_ = np.interp(at, rl.values, p.real), np.interp(at, rl.values, p.imag)
            ax.plot(re_, im_, "o", ms=5, mfc="white", mec=colour, mew=1.2, zorder=4)
            for x, y, t in zip(re_, im_, at_txt):
                if y >= 0 and (frame is None or (-frame <= x <= 0.35 * frame and y <= 1.05 * frame)):
                    ax.annotate(t, (x, y), xytext=(4, 3) if twin % 2 == 0 else (-18, -9),
                                textcoords="offset points", fontsize=7, color=colour)
    ax.axvline(0, color="k", lw=0.6)
    if frame is not None:
        ax.set_xlim(-frame, 0.35 * frame)
        ax.set_ylim(-0.1 * frame, 1.05 * frame)
    ax.set_xlabel("Re s [1/s]")
    ax.set_ylabel("Im s [rad/s]")
    where = f" at {rl.speed_m_s / MPH:.0f} mph" if rl.speed_m_s else ""
    ax.set_title(_wrapped(title or f"Root locus against {rl.param} "
                          f"({rl.values[0]:.3g} → {rl.values[-1]:.3g}){where}"), fontsize=10)
    ax.grid(True, lw=0.3)
    what = "speed [mph]" if rl.param == "speed" else str(rl.param)
    first, last = ((f"{v / MPH:.3g} mph" for v in (rl.values[0], rl.values[-1])) if rl.param == "speed"
                   else (f"{v:.3g}" for v in (rl.values[0], rl.values[-1])))
    handles = [Line2D([], [], color=c, lw=2, label=lab) for lab, c in colours.items()]
    handles += [Line2D([], [], color="0.6", lw=0.8, label="other branches")] if rl.poles.shape[1] > len(marks) else []
    handles += [Line2D([], [], ls="none", marker="o", color="k", ms=4, label=f"start ({first})"),
                Line2D([], [], ls="none", marker="x", color="k", ms=5, label=f"end ({last})")]
    if marks and at:
        handles.append(Line2D([], [], ls="none", marker="o", mfc="white", mec="k", ms=5,
                              label=f"labelled: {what} {', '.join(at_txt)}"))
    ax.legend(handles=handles, fontsize=7, loc="best")
    fig.subplots_adjust(left=0.13, right=0.97, bottom=0.1, top=0.88 if "\n" in ax.get_title() else 0.92)
    return fig


def plot_stability_map(smap, *, value_label=None, title=None):
    """Unstable region (shaded) over parameter × speed (ft/s, as the thesis plots)."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    V = smap.speeds / FT
    ax.contourf(V, smap.values, (~smap.stable).astype(float), levels=[0.5, 1.5], colors=["0.7"])
    ax.contour(V, smap.values, smap.stable.astype(float), levels=[0.5], colors="k", linewidths=1)
    ax.set_xlabel("speed V [ft/s]")
    ax.set_ylabel(value_label or str(smap.param))
    ax.set_title(title or f"Stability map ({smap.mode}); shaded = unstable")
    _layout(fig)
    return fig


def line_figure(curves, *, xlabel, ylabel, title, log=False, hline=None):
    """One axes of labelled curves ``[(x, y, label), …]``; ``log`` for log-log axes,
    ``hline`` draws a reference line.  Returns the Figure."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for x, y, label in curves:
        (ax.loglog if log else ax.plot)(x, y, label=label)
    if hline is not None:
        ax.axhline(hline, color="k", lw=0.6)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    _plain_log_labels(ax)
    _layout(fig)
    return fig


def plot_tracking(results, *, title=None):
    """RMS tracking error (in) against speed (mph) for ``{label: TrackingError}``."""
    return line_figure([(te.speeds / MPH, te.rms_inch, label) for label, te in results.items()],
                       xlabel="speed [mph]", ylabel="RMS tracking error [in]",
                       title=title or "RMS tracking error (Eq. 4.4.3)")


def plot_curving(results, *, title=None, stable=None, reference=None, closed_form=False, pure_rolling=None):
    """Steady curving error y_b·R (in·ft, the thesis's Ch. 10 unit) against speed (ft/s).

    ``results``: {label: SteadyCurving}; ``stable``: {label: bool array over its speeds} —
    the curve is drawn only where the closed loop is stable (a steady state exists);
    ``reference``: {label: SteadyCurving} drawn grey dashed (e.g. the passive vehicle);
    ``closed_form``: also draw each result's closed form (Eqs. 10.2.18–20, LMO
    relative-sensing laws) where it has one, and cite the equations in the title only then;
    ``pure_rolling``: r₀h/α (m², Eq. 10.2.21) drawn as a black horizontal line.
    """
    fig, ax = plt.subplots(figsize=(6.5, 4))
    drew_cf = False
    if pure_rolling is not None:
        ax.axhline(pure_rolling / (INCH * FT), color="k", lw=1.0, ls="-", alpha=0.7,
                   label=f"pure rolling r₀h/α = {pure_rolling / (INCH * FT):.0f} in·ft (Eq. 10.2.21)")
    for label, c in (reference or {}).items():
        for s in c.trucks:
            ax.plot(c.speeds / FT, c.yR[s] / (INCH * FT), color="0.45", ls="--", lw=1.2,
                    label=f"{label}{' truck ' + s if s else ''}")
    for label, c in results.items():
        ok = np.ones(len(c.speeds), bool) if stable is None or label not in stable else np.asarray(stable[label])
        for s in c.trucks:
            y = np.where(ok, c.yR[s] / (INCH * FT), np.nan)
            line, = ax.plot(c.speeds / FT, y, label=f"{label}{' truck ' + s if s else ''}")
        if closed_form and c.closed_form:
            ax.plot(c.speeds / FT, np.where(ok, c.closed_form["y_b_R_m2"] / (INCH * FT), np.nan), "k:", lw=1.6,
                    label=f"{label}: closed form (Eqs. 10.2.18–20)")
            drew_cf = True
        if not ok.all():
            v = c.speeds[np.argmin(ok)] if ok[0] else c.speeds[0]
            ax.axvline(v / FT, color=line.get_color(), lw=0.6, ls="-.")
            ax.plot([], [], color=line.get_color(), lw=0.6, ls="-.",
                    label=f"{label}: unstable from {v / FT:.0f} ft/s (no steady state)" if ok[0]
                    else f"{label}: unstable at the low end")
    ax.set_xlabel("speed [ft/s]")
    ax.set_ylabel("y_b·R [in·ft]")
    ax.set_title(_wrapped((title or "Steady curving error y_b·R (linear equilibrium K q = F)")
                          + ("; dotted: closed form, Eqs. 10.2.18–20" if drew_cf else "")), fontsize=10)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    _layout(fig)
    return fig


def plot_damping_vs_speed(speeds, damping, labels, *, title=None):
    """Damping ratio of the least-damped mode against speed (ft/s), thesis Fig. 3-13 style."""
    V = np.asarray(speeds) / FT
    return line_figure([(V, z, lab) for z, lab in zip(damping, labels)], xlabel="speed [ft/s]",
                       ylabel="damping ratio ζ", title=title or "Least-damped mode", hline=0.0)


def plot_loop(omega, responses, *, title=None):
    """Bode (magnitude, phase) and Nyquist plots of loop frequency responses at ``omega``
    (rad/s); ``responses`` maps a label (e.g. the speed) to the complex response.  The
    −1 point is marked.  Returns the Figure."""
    fig, axs = plt.subplots(1, 3, figsize=(11, 3.6))
    f = np.asarray(omega) / (2 * np.pi)
    r = 2.0
    for label, H in responses.items():
        H = np.asarray(H)
        line, = axs[0].loglog(f, np.abs(H), label=label)
        axs[1].semilogx(f, np.degrees(np.unwrap(np.angle(H))), color=line.get_color())
        axs[2].plot(H.real, H.imag, lw=1, color=line.get_color())
        axs[2].plot(H.real, -H.imag, lw=0.8, ls="--", color=line.get_color())
        r = max(r, min(10.0, float(np.nanmax(np.abs(H)))))
    axs[0].axhline(1, color="k", lw=0.6)
    axs[0].set_xlabel("frequency [Hz]")
    axs[0].set_ylabel("|L|")
    axs[0].legend(fontsize=7)
    axs[1].set_xlabel("frequency [Hz]")
    axs[1].set_ylabel("phase of L [deg]")
    axs[2].plot([-1], [0], "r+", ms=10)
    axs[2].legend(handles=[Line2D([], [], color="k", lw=1, label="ω > 0"),
                           Line2D([], [], color="k", lw=0.8, ls="--", label="ω < 0 (mirror)"),
                           Line2D([], [], color="r", marker="+", ls="none", ms=8, label="−1")], fontsize=7)
    axs[2].set_xlim(-r, r)
    axs[2].set_ylim(-r, r)
    axs[2].set_xlabel("Re L")
    axs[2].set_ylabel("Im L")
    for ax in axs:
        ax.grid(True, lw=0.3)
    _plain_log_labels(*axs)
    fig.suptitle(_wrapped(title or "Loop at the actuator: Bode and Nyquist", 110), fontsize=10)
    _layout(fig, wide=True)
    return fig


#: resolution of every saved figure (dots per inch)
DPI = 120


def save(fig, path):
    """Save a figure as PNG without time-dependent metadata, and close it."""
    fig.savefig(path, dpi=DPI, metadata={"Software": None}, pil_kwargs={"compress_level": 1})
    plt.close(fig)
