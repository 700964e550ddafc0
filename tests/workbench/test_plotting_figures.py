"""What the figures show (issue 16.7): one legend entry per branch label and a speed scale
on root loci against speed, the ASD reference lines and Nyquist line styles in the legend,
curving drawn only where the closed loop is stable and the closed form cited only where
drawn, saved at ≥ 120 dpi."""
import struct

import numpy as np
import pytest

from workbench import root_locus, spectral_abscissa, steady_curving
from workbench.app import plotting
from workbench.app.report.render import hunting_branches
from workbench.closedloop import as_model
from conftest import FT, MPH


def _legend(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


@pytest.fixture(scope="module")
def rpb_locus(baseline):
    fam = dict(params=baseline, carbody="rpb", truck="rc")
    rl = root_locus(fam, "speed", np.linspace(1.0, 120.0, 60))
    return rl, *hunting_branches(rl, as_model(fam))


def test_root_locus_one_legend_entry_per_label_and_speeds_marked(rpb_locus):
    rl, marks, frame = rpb_locus
    fig = plotting.plot_root_locus(rl, mark=marks, frame=frame, title="x" * 120)
    ax = fig.axes[0]
    labels = _legend(ax)
    assert len(labels) == len(set(labels)) and set(marks.values()) <= set(labels)
    assert any("50, 100, 150, 200" in t for t in labels)
    assert {"50", "100", "150", "200"} <= {t.get_text() for t in ax.texts}     # labelled along a branch
    # a marked 100 mph dot lies on its branch, interpolated at 100 mph (1e-9 of the frame)
    b = next(iter(marks))
    want = np.interp(100 * MPH, rl.values, rl.poles[:, b].imag)
    dots = [ln for ln in ax.lines if ln.get_marker() == "o" and len(ln.get_ydata()) == 4]
    assert any(abs(ln.get_ydata()[1] - want) < 1e-9 * frame for ln in dots)
    assert "\n" in ax.get_title()                                              # long titles wrap


def test_asd_and_nyquist_legends_name_their_reference_lines(baseline):
    from workbench import acceleration_psd
    m = as_model(dict(params=baseline, carbody="lmo"))
    a = acceleration_psd(m, np.logspace(-1, 2, 200), [100 * MPH])
    labels = _legend(plotting.plot_asd(a).axes[0])
    assert any(t.startswith("LFA") for t in labels) and any(t.startswith("HFE") for t in labels)
    w = np.logspace(-1, 2, 50)
    fig = plotting.plot_loop(w, {"a": 1 / (1j * w + 1)})
    assert _legend(fig.axes[2]) == ["ω > 0", "ω < 0 (mirror)", "−1"]


def test_curving_stops_at_the_loss_of_stability_and_cites_the_closed_form_only_when_drawn(baseline):
    """RC-LMO ε1 = 1 loses stability near 286 ft/s: no curving is drawn above it; the
    closed form (Eqs. 10.2.18–20) is cited only when its curve is on the figure."""
    fam = dict(params=baseline, carbody="lmo", truck="rc", eps=(1.0, 0.0, 0.0))
    model = as_model(fam)
    V = np.linspace(0.5, 600 * FT, 40)
    ok = spectral_abscissa(model, V) <= 1e-9
    assert ok[0] and not ok[-1]
    c = steady_curving(model, V)
    ref = steady_curving(dict(params=baseline, carbody="lmo", truck="rc"), V)
    fig = plotting.plot_curving({"s": c}, stable={"s": ok}, reference={"passive": ref}, closed_form=True)
    ax = fig.axes[0]
    main = next(ln for ln in ax.lines if ln.get_label() == "s")
    y = np.asarray(main.get_ydata(), float)
    assert np.all(np.isnan(y[~ok])) and np.all(np.isfinite(y[ok]))
    assert "10.2.18" in ax.get_title() and "passive" in _legend(ax)
    plain = plotting.plot_curving({"s": c}, stable={"s": ok}).axes[0]
    assert "10.2.18" not in plain.get_title() and not any("closed form" in t for t in _legend(plain))


def test_figures_are_saved_at_120_dpi_or_more(tmp_path, baseline):
    fig = plotting.line_figure([([0, 1], [0, 1], "a")], xlabel="x", ylabel="y", title="t")
    w_in = fig.get_size_inches()[0]
    plotting.save(fig, tmp_path / "f.png")
    data = (tmp_path / "f.png").read_bytes()
    width = struct.unpack(">I", data[16:20])[0]                # IHDR width, px
    assert width >= 120 * w_in - 1
