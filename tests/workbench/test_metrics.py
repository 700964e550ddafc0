"""Typed results (issue 24, point 3): a scorecard row is a :class:`ScorecardRow` whose
``to_dict()`` is the row the report writes to numbers.json; the metrics (name, unit, which
way is better) are defined once in :data:`workbench.analysis.metrics.METRICS` and the
ranking of ``compare`` and the bold of the report's comparison tables follow them; a
design's facts follow its method."""
import dataclasses
import json
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import plants
from controllers import ScheduledController, gains_controller, load_controller, relative_steering
from controllers.design.result import Design
from plants import ModelError
from workbench.analysis import compare as compare_mod
from workbench.analysis.compare import compare
from workbench.analysis.curving import steady_curving
from workbench.analysis.effort import actuator_rms
from workbench.analysis.margins import fed_actuators, loop_margins, multiloop_disk_margin
from workbench.analysis.metrics import DIMENSIONLESS, METRICS, metric
from workbench.analysis.modes import modes
from workbench.analysis.power import control_power
from workbench.analysis.ride import acceleration_psd, ride_indices
from workbench.analysis.scorecard import STABLE_ONLY, Scorecard, ScorecardRow, score
from workbench.analysis.stability import stability_status
from workbench.analysis.tracking import rms_tracking_error
from workbench.app.report import comparison as report_cmp
from workbench.app.report import targets as report_targets
from workbench.closedloop import closed_loop
from gfm_tables import tables
from conftest import FT, INCH, MPH

ROOT = Path(__file__).resolve().parents[2]
CONTROLLERS = ROOT / "reports" / "designs" / "controllers"
F_HZ = np.logspace(-1, 2, 1500)          # the scorecard's frequency grid


def _expected_row(model, V, margins=True) -> dict:
    """The former dict row, key by key in its order, from the analyses themselves."""
    worst = modes(model, V)[0]
    ok, status = stability_status(model, [V])
    d = {"speed_m_s": float(V), "speed_mph": float(V / MPH), "speed_ft_s": float(V / FT), "stable": bool(ok[0]),
         "least_damped": {"damping_ratio": worst.damping_ratio, "frequency_hz": worst.frequency_hz,
                          "label": worst.label},
         "status": status[0], "margins": {}, "multiloop": None}
    try:
        cv = steady_curving(model, [V])
        d["curving_yR_m2"] = {t: float(cv.yR[t][0]) for t in cv.trucks}
        d["curving_ymaxR_m2"] = {t: float(cv.y_max_R[t][0]) for t in cv.trucks}
    except ModelError as exc:
        d["curving_yR_m2"] = d["curving_ymaxR_m2"] = None
        d["curving_note"] = str(exc)
    if not d["stable"]:
        return d
    lmo = model.config["carbody"] == "lmo"
    ride = {}
    for loc in (["a_c"] if lmo else ["a_c1", "a_c", "a_c2"]):
        a = acceleration_psd(model, F_HZ, [V], location=loc)
        fp, pp = a.peak((0.3, 5.0))
        ri = ride_indices(a)
        ride[loc] = {"asd_peak_hz": float(fp[0]), "asd_peak_g2_per_hz": float(pp[0]), "rms_g": float(ri.rms_g[0]),
                     "iso_awd_m_s2": float(ri.iso_awd_m_s2[0]), "iso_comfort": ri.iso_comfort[0],
                     "sperling_wz": float(ri.sperling_wz[0])}
    worst_loc = sorted(ride, key=lambda k: -ride[k]["iso_awd_m_s2"])[0]
    d["ride"], d["ride_location"] = ride, worst_loc
    d.update(ride[worst_loc])
    d["rms_te_m"] = {t: float(rms_tracking_error(model, [V], output=t).rms_m[0])
                     for t in (["te"] if lmo else ["te1", "te2"])}
    cp = control_power(model, [V])
    d["control_power_w"], d["control_power_hp"] = float(cp.watts[0]), float(cp.hp[0])
    eff = actuator_rms(model, [V])
    d["rms_effort"] = {k: {"value": float(v[0]), "unit": eff.units[k]} for k, v in eff.rms.items()}
    d["rms_effort_band_hz"] = list(eff.band_hz)
    if margins:
        fed = fed_actuators(model)
        d["margins"] = {a: loop_margins(model, V, a).to_dict() for a in fed}
        if len(fed) > 1:
            d["multiloop"] = multiloop_disk_margin(model, V).to_dict()
        elif fed:
            m = d["margins"][fed[0]]
            d["multiloop"] = {"actuators": [fed[0]], "speed_m_s": float(V), "disk_alpha": m["disk_alpha"],
                              "closed_loop_stable": m["closed_loop_stable"]}
    return d


def _scheduled(baseline):
    K1 = gains_controller(relative_steering(baseline, (1, 1, 0)), "lmo", name="k")
    K2 = gains_controller(relative_steering(baseline, (2, 0.5, 0)), "lmo", name="k")
    return ScheduledController([(1 / 150, K1), (1 / 20, K2)])


CASES = {
    "passive LMO": lambda b: (dict(params=b, carbody="lmo"), None, ["100 mph"], True),
    "passive RPB": lambda b: (dict(params=b, carbody="rpb"), None, ["100 mph"], False),
    "thesis eps=(1,0,0) RPB, stable and unstable": lambda b: (dict(params=b, carbody="rpb", eps=(1, 0, 0)), None,
                                                              ["100 mph", "210 mph"], True),
    "fixed controller RPB": lambda b: (dict(params=b, carbody="rpb"),
                                       load_controller(CONTROLLERS / "whole-range-fixed-rpb.mat"), ["100 mph"], True),
    "scheduled LMO": lambda b: (dict(params=b, carbody="lmo"), _scheduled(b), [30.0, 120.0], True),
    "series yaw RPB (no curving number)": lambda b: (dict(params=b.replace(B_b=2e6), carbody="rpb",
                                                          yaw_secondary="series"), None, ["60 mph"], False),
}


@pytest.mark.parametrize("case", list(CASES))
def test_row_to_dict_is_the_former_dict_row(baseline, case):
    family, K, speeds, margins = CASES[case](baseline)
    sc = score(family, K, speeds=speeds, speed_range=(20, 150), n_grid=50, margins=margins)
    loop = closed_loop(family, K)
    for r in sc.rows:
        assert isinstance(r, ScorecardRow)
        want = _expected_row(loop.model(r.speed_m_s), r.speed_m_s, margins)
        got = r.to_dict()
        assert list(got) == list(want)                      # same keys in the same order
        assert got == want
        assert ScorecardRow.from_dict(got) == r
    assert sc.to_dict()["rows"] == [r.to_dict() for r in sc.rows]
    assert any(not r.stable for r in sc.rows) == (case == "thesis eps=(1,0,0) RPB, stable and unstable")


def test_committed_numbers_have_the_rows_keys():
    """Every row of reports/designs/numbers.json is a to_dict() record plus the report's own
    two keys, so the typed row reads it back and writes the same keys."""
    records = json.loads((ROOT / "reports" / "designs" / "numbers.json").read_text())
    report_keys = {"table", "rms_te_in"}
    for rec in records:
        for d in rec["speeds"]:
            r = ScorecardRow.from_dict(d)
            assert set(r.to_dict()) == set(d) - report_keys, rec["name"]
            assert (set(d) & report_keys == report_keys) == r.stable


def test_unstable_row_has_no_stationary_numbers_and_reads_as_a_mapping():
    base = dict(speed_m_s=93.9, speed_mph=210.0, speed_ft_s=308.0, least_damped={}, status="unstable (ζ = -0.01)")
    r = ScorecardRow(stable=False, **base)
    assert "rms_g" not in r and r.get("iso_awd_m_s2") is None and "curving_note" not in r
    with pytest.raises(KeyError):
        r["rms_te_m"]
    assert r["status"] == r.status and dict(r) == r.to_dict()
    with pytest.raises(ValueError, match="an unstable row has no"):
        ScorecardRow(stable=False, rms_g=0.01, **base)
    with pytest.raises(ValueError, match="a stable row needs"):
        ScorecardRow(stable=True, **base)
    assert STABLE_ONLY[0] == "ride" and STABLE_ONLY[-1] == "rms_effort_band_hz"


@pytest.fixture(scope="module")
def three_lmo_cards():
    """LMO at 100 mph: passive, ε = (1, 0, 0), ε = (1, 1, 1) and the whole-range fixed law
    (three with feedback; the fixed law absorbs power, so the least in size is not the least)."""
    b = plants.thesis_baseline()
    fam = dict(params=b, carbody="lmo")
    cards = [score(fam | extra, speeds=["100 mph"], speed_range=(20, 150), n_grid=50, name=name)
             for name, extra in (("passive", {}), ("eps100", {"eps": (1, 0, 0)}), ("eps111", {"eps": (1, 1, 1)}))]
    K = load_controller(CONTROLLERS / "whole-range-fixed-lmo.mat")
    cards.append(score(fam, K, speeds=["100 mph"], speed_range=(20, 150), n_grid=50, name="fixed"))
    assert cards[-1].rows[0].control_power_hp < 0
    return cards


def test_every_metric_names_a_row_field_and_has_a_unit(three_lmo_cards):
    fields = {f.name for f in dataclasses.fields(ScorecardRow)}
    row = three_lmo_cards[1].rows[0]
    assert row.stable and row.margins
    assert len({m.key for m in METRICS}) == len(METRICS)
    for m in METRICS:
        assert m.field in fields, m.key
        assert m.unit and m.better in ("lower", "higher"), m.key
        assert (m.unit in m.header) == (m.unit != DIMENSIONLESS), m.key
        v = m.read(row)
        assert isinstance(v, float) and not math.isnan(v), m.key        # ±inf: no crossing that side
    # the readers agree with the rows' own numbers
    assert metric("rms_te_in").read(row) == max(row.rms_te_m.values()) / INCH
    assert metric("curving_in_ft").read(row) == abs(row.curving_yR_m2[""]) / (INCH * FT)


def test_consumers_take_their_metrics_from_the_one_list():
    ids = {id(m) for m in METRICS}
    for chosen in (compare_mod.RANKED, report_cmp.METRIC_COLUMNS, report_cmp.MARGIN_COLUMNS,
                   (report_targets.TE, report_targets.ASD, report_targets.POWER, report_targets.MULTILOOP)):
        assert all(id(m) in ids for m in chosen)


def _result(sc):
    """A card as the report holds it (render.analyze's record, the parts the tables read)."""
    st = sc.stability
    rows = [r.to_dict() | ({"rms_te_in": metric("rms_te_in").read(r)} if r.stable else {}) for r in sc.rows]
    return {"name": sc.name, "speeds": rows,
            "critical": {"speed_range_m_s": list(sc.speed_range_m_s), "stable_at_start": st["stable_at_start"],
                         "crossings": st["crossings"]}}


def test_compare_ranks_lower_and_higher_the_metrics_way(three_lmo_cards):
    cards = three_lmo_cards
    rows = {c.name: c.rows[0] for c in cards}
    best = compare(cards).best[0]
    iso = {n: r.iso_awd_m_s2 for n, r in rows.items()}
    assert best["iso_awd_m_s2"] == (min(iso.values()), [min(iso, key=iso.get)])
    te = {n: max(r.rms_te_m.values()) / INCH for n, r in rows.items()}
    assert best["rms_te_in"][1] == [min(te, key=te.get)]
    alpha = {n: r.multiloop["disk_alpha"] for n, r in rows.items() if r.multiloop}
    assert best["multiloop_disk_alpha"] == (max(alpha.values()), [max(alpha, key=alpha.get)])
    assert len(set(iso.values())) == 4 and len(alpha) == 3     # a ranking that could go either way


def _bold_column(md, header):
    t = next(t for t in tables(md) if header in t.header)
    j = t.header.index(header)
    return [r[0] for r in t.rows if r[j].startswith("**")], t


def test_report_bolds_the_lowest_and_the_highest_the_metrics_way(three_lmo_cards):
    results = [_result(c) for c in three_lmo_cards]
    md = "\n".join(report_cmp._speed_tables(results, 0))
    rows = {c.name: c.rows[0] for c in three_lmo_cards}
    asd = {n: r.asd_peak_g2_per_hz for n, r in rows.items()}
    assert _bold_column(md, "ASD peak [g²/Hz]")[0] == [min(asd, key=asd.get)]
    wz = {n: r.sperling_wz for n, r in rows.items()}
    assert _bold_column(md, "Sperling W_z")[0] == [min(wz, key=wz.get)]
    alpha = {n: r.multiloop["disk_alpha"] for n, r in rows.items() if r.multiloop}
    assert _bold_column(md, "multi-loop disk α")[0] == [max(alpha, key=alpha.get)]
    power = {n: abs(r.control_power_hp) for n, r in rows.items()}
    assert _bold_column(md, "power [hp] (best: least in size)")[0] == [min(power, key=power.get)]


def test_flipping_a_metrics_direction_flips_the_ranking(three_lmo_cards, monkeypatch):
    """The direction is read from the Metric objects, not restated by compare or the report."""
    flipped = tuple(dataclasses.replace(m, better="higher") if m.key == "iso_awd_m_s2" else m
                    for m in compare_mod.RANKED)
    monkeypatch.setattr(compare_mod, "RANKED", flipped)
    iso = {c.name: c.rows[0].iso_awd_m_s2 for c in three_lmo_cards}
    assert compare(three_lmo_cards).best[0]["iso_awd_m_s2"][1] == [max(iso, key=iso.get)]
    cols = tuple(dataclasses.replace(m, better="higher") if m.key == "iso_awd_m_s2" else m
                 for m in report_cmp.METRIC_COLUMNS)
    monkeypatch.setattr(report_cmp, "METRIC_COLUMNS", cols)
    md = "\n".join(report_cmp._speed_tables([_result(c) for c in three_lmo_cards], 0))
    assert _bold_column(md, "ISO a_w [m/s²]")[0] == [max(iso, key=iso.get)]


def test_scorecard_types_rows_given_as_records(three_lmo_cards):
    sc = three_lmo_cards[1]
    again = Scorecard(sc.name, sc.description, sc.speed_range_m_s, sc.stability, [r.to_dict() for r in sc.rows])
    assert again.rows == sc.rows and again.text() == sc.text()


# -- Design.facts follows the method ---------------------------------------------------------

_NORMS = {"h2_norm": {"lyapunov": 3.3, "frequency_integration": 3.3},
          "hinf_norm": {"slicot_ab13dd": 19.1, "frequency_sweep": 19.1}}
_OTHERS = {"spec": "GM ≥ 6 dB both sides", "spec_met": True, "spec_slack": 1.0,
           "targets": {"GM upper ≥ 6 dB": {"met": True}}, "gamma": 2.0, "lmi_recheck_vertex_max_eig_relative": [1e-9],
           "gamma_solver": 1.05, "gamma_recomputed": {"slicot_ab13dd": 1.05, "frequency_sweep": 1.05}}


def _design(method, info, problem=True, controller=None):
    return Design(controller or SimpleNamespace(nstates=4), method,
                  SimpleNamespace(speed=44.704) if problem else None, {"solver": "s", "status": "solved"} | info)


@pytest.mark.parametrize("method,says", [
    ("lqg", ["H2 cost", "‖T_zw‖∞ on the design model"]),
    ("hinf", ["H2 cost", "‖T_zw‖∞ on the design model", "the synthesis: γ = 1.05"]),
    ("loop_shaping", ["GM ≥ 6 dB both sides: met"]),
    ("fixed", ["tuning targets all met"]),
])
def test_facts_say_what_the_method_computes_whatever_else_info_holds(method, says):
    text = " | ".join(_design(method, _NORMS | _OTHERS if method in ("lqg", "hinf") else _OTHERS).facts())
    for s in says:
        assert s in text, (method, s)
    kinds = {"H2 cost": method in ("lqg", "hinf"), "γ = 1.05 (solver)": method == "hinf",
             "GM ≥ 6 dB": method == "loop_shaping", "tuning targets": method == "fixed", "LPV γ": False}
    for s, expected in kinds.items():
        assert (s in text) == expected, (method, s, text)


def test_facts_of_a_scheduled_synthesis_and_of_laws_read_from_files(baseline):
    sched = _design("scheduled", _OTHERS, problem=False, controller=_scheduled(baseline))
    assert sched.facts()[1].startswith("LPV γ = 2; vertex LMIs re-checked")
    note = "scored on the vehicle saved with the law (params_si)"
    for method in ("hinf", "fixed", "scheduled", "file"):     # a file names its method; it has no problem
        d = Design(SimpleNamespace(nstates=4), method, None, {"file": "k.mat", "meta": {}, "note": note} | _NORMS)
        assert d.facts() == ["solver — (—)", note], method
