"""The railwb command line: what it prints against the thesis and independent
computations (words, units, directions), and one clear line for every bad input."""
import json
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

import plants
import workbench
from workbench.app.cli import main
from workbench.app.study import DEFAULT_STUDY, StudyError, load_study
from conftest import FT, MPH, SLOW_EXAMPLES

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
G = 9.80665                       # m/s², standard gravity (typed here)
A_RAIL = 1.2566e-6 * 0.3048       # m, rail roughness of Eq. 3.11.3 (typed here)


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def _direct_abscissa(p, carbody, V, gains=None):
    """max Re λ from the plant's own poles (no workbench code)."""
    return plants.build(p, carbody, speed=V, gains=gains).poles().real.max()


def test_default_study_file_equals_embedded():
    doc = tomllib.loads((EXAMPLES / "default_study.toml").read_text())
    assert doc == DEFAULT_STUDY


def test_presets(capsys):
    code, out, _ = run(capsys, "presets", "--json")
    data = json.loads(out)
    # Table 3-5: K_b = 4.196e8 slug·in²/s² = 3.9507e6 N·m/rad (1 slug·in² = 14.5939·0.0254² kg·m²)
    assert code == 0 and data["vehicles"]["thesis_baseline"]["K_b"] == pytest.approx(4.196e8 * 14.593902937 * 0.0254**2)
    code, out, _ = run(capsys, "presets")
    assert "thesis_baseline: m_b 9983.0 kg" in out and "K_b 3.951e+06 N*m/rad" in out


def test_stability_text_against_the_thesis(capsys, baseline):
    """RC-LMO passive: loses stability at 294 ft/s (§4.1, 2 %); the line gives the speed in
    m/s, ft/s and mph (exact definitions) and the mode that crosses: the plant's own
    rightmost pole just above V_c.  At 100 mph it is stable with ζ = 0.0435 (README)."""
    code, out, _ = run(capsys, "stability", "--design", "0")
    assert code == 0
    m = re.search(r"  (loses|regains) stability at ([\d.]+) m/s \(([\d.]+) ft/s, ([\d.]+) mph\): "
                  r"(secondary hunting|primary hunting|yaw mode \(fishtail\)), ([\d.]+) Hz", out)
    way, v, vft, vmph, label, f = m.groups()
    v, vft, vmph, f = float(v), float(vft), float(vmph), float(f)
    assert way == "loses" and vft == pytest.approx(294, rel=0.02)
    assert vft == pytest.approx(v / 0.3048, abs=0.06) and vmph == pytest.approx(v * 3600 / 1609.344, abs=0.06)
    lam = plants.build(baseline, speed=v + 0.01).poles()
    top = lam[np.argmax(lam.real)]
    assert f == pytest.approx(abs(top.imag) / (2 * np.pi), abs=6e-4)
    assert _direct_abscissa(baseline, "lmo", v - 0.02) < 0 < _direct_abscissa(baseline, "lmo", v + 0.02)
    assert re.search(r"  100 mph: stable; least damped 0\.927 Hz, ζ = 0\.0435 \(primary hunting\)", out)
    assert re.search(r"  200 mph: stable; ", out)                # 89.41 m/s, just below V_c
    code, out, _ = run(capsys, "stability", "--design", "RC-RPB, passive")     # RC-RPB: V_c 280 ft/s (§9.2)
    assert re.search(r"  200 mph: unstable; least damped [\d.]+ Hz, ζ = -0\.\d+", out)
    data = json.loads(run(capsys, "stability", "--json", "--design", "RC-RPB, passive")[1])[0]
    assert data["speeds"][2]["stable"] is False and data["speeds"][2]["status"].startswith("unstable (ζ = -")


@pytest.mark.parametrize("speeds", ["1:300:150", "300:1:150"])
def test_sweep_directions_against_direct_poles(capsys, baseline, speeds):
    """RPB with ε = (1, 1, 0) loses, regains and loses stability as speed rises (§9.4); the
    text and the JSON say so for an ascending and a descending --speeds, and every cell's
    direction agrees with the plant's own poles at the cell's ends.  (The design is the
    RC-RPB with ε = (1, 1, 1); sweeping ε3 from 0 gives (1, 1, 0).)"""
    code, out, _ = run(capsys, "sweep", "--design", "RC-RPB, steering ε=(1, 1, 1)", "--param", "eps3", "--values", "0:0.001:2",
                       "--speeds", speeds, "--mode", "full")
    assert code == 0
    row = next(ln for ln in out.splitlines() if ln.startswith("  eps3 = 0 (dimensionless): "))
    cells = re.findall(r"(loses|regains) in ([\d.]+)–([\d.]+) m/s", row)
    assert [c[0] for c in cells] == ["loses", "regains", "loses"]
    s = 4 * baseline.f * baseline.h * baseline.alpha / baseline.r_0          # Eq. 7.1.4, typed
    g = {"D1": s, "D2": s, "D3": 0.1 * s, "D4": 0.1 * s}                        # ε = (1, 1, 0)
    for way, lo, hi in cells:
        a, b = (_direct_abscissa(baseline, "rpb", float(x), g) for x in (lo, hi))
        assert (a < 0 < b) if way == "loses" else (b < 0 < a)
    data = json.loads(run(capsys, "sweep", "--json", "--design", "RC-RPB, steering ε=(1, 1, 1)", "--param", "eps3", "--values",
                          "0:0.001:2", "--speeds", speeds, "--mode", "full")[1])[0]
    assert [c["direction"] for c in data["boundary"][0]["changes"]] == ["loses", "regains", "loses"]
    assert data["columns_unit"] == "m/s"


def test_sweep_eps_on_a_passive_design_and_two_parameters(capsys, baseline):
    """ε1 on the passive RC-LMO adds steering gains to it (ε1 = 0 is the passive vehicle:
    V_c 294 ft/s); a K_b × f map at one speed names its axes and units."""
    code, out, _ = run(capsys, "sweep", "--design", "0", "--param", "eps1", "--values", "0:1:2",
                       "--speeds", "60:100:41", "--mode", "full")
    cell = re.search(r"eps1 = 0 \(dimensionless\): loses in ([\d.]+)–([\d.]+) m/s", out)
    assert float(cell[1]) <= 294 * FT * 1.02 and float(cell[2]) >= 294 * FT * 0.98
    code, out, _ = run(capsys, "sweep", "--design", "0", "--param", "K_b", "--values", "1e6:8e6:8",
                       "--param2", "f", "--values2", "6e6:2e7:8", "--speed", "80 m/s")
    assert code == 0 and "K_b × f" in out and re.search(r"K_b = 1e\+06 N\*m: ", out)
    assert re.search(r"(loses|regains) in [\d.e+]+–[\d.e+]+ N", out)


def test_asd_text_rms_is_in_g(capsys, baseline):
    """RMS over 0.3–30 Hz in g (and ISO a_w in m/s²) against an independent integral: the
    plant's exact-delay response |G_a|², rail PSD A·V/ω² (Eq. 3.11.1), ∫ df on a dense
    uniform grid.  The printed value has 4 decimals (±5e-5 g)."""
    code, out, _ = run(capsys, "asd", "--design", "0", "-n", "800")
    assert code == 0
    line = next(ln for ln in out.splitlines() if ln.startswith("  100 mph: "))
    m = re.search(r"peak ([\d.]+) Hz, ([\d.e+-]+) g²/Hz; RMS ([\d.]+) g; ISO a_w ([\d.]+) m/s² "
                  r"\((not uncomfortable)\); W_z ([\d.]+)", line)
    assert m, line
    V = 100 * MPH
    f = np.linspace(0.3, 30.0, 60001)
    Ga = plants.build(baseline, speed=V).frequency_response(2 * np.pi * f, outputs="a_c")("a_c")
    asd_m2 = np.abs(Ga) ** 2 * A_RAIL * V / (2 * np.pi * f) ** 2 * 2 * np.pi     # (m/s²)²/Hz
    rms_g = np.sqrt(np.trapezoid(asd_m2, f)) / G
    assert float(m[3]) == pytest.approx(rms_g, abs=6e-5)
    assert 0.9 <= float(m[1]) <= 1.0                                            # Fig. 4-3
    assert float(m[4]) < 0.315                                                  # "not uncomfortable"


def test_asd_unstable_speed_and_band_independent_indices(capsys):
    code, out, _ = run(capsys, "asd", "--design", "RC-RPB, passive")                          # RC-RPB passive
    assert re.search(r"  200 mph: unstable \(ζ = -0\.\d+ at 1\.\d+ Hz\): no ASD or ride indices", out)
    data = json.loads(run(capsys, "asd", "--json", "--design", "RC-RPB, passive")[1])[0]
    assert data["ride"]["rms_g"][2] is None and data["peak_hz"][2] is None
    # --fmin/--fmax that miss the ISO and Sperling bands: the indices are those of the full band
    narrow = json.loads(run(capsys, "asd", "--json", "--design", "0", "--fmin", "1", "--fmax", "3")[1])[0]
    full = json.loads(run(capsys, "asd", "--json", "--design", "0")[1])[0]
    assert narrow["ride"]["iso_awd_m_s2"] == pytest.approx(full["ride"]["iso_awd_m_s2"], rel=1e-4)


def test_margins(capsys):
    code, out, _ = run(capsys, "margins", "--json", "--design", "RC-LMO, steering ε=(1, 0, 0)")
    m = json.loads(out)[0]["margins"][0]
    api = workbench.loop_margins(dict(params=plants.thesis_baseline(), eps=(1, 0, 0)), 100 * MPH, "T_bc")
    assert code == 0 and m["gain_margin_upper"] == pytest.approx(api.gain_margin_upper)


def test_help_for_each_subcommand(capsys):
    for sub in ("report", "stability", "asd", "sweep", "margins", "presets"):
        with pytest.raises(SystemExit) as e:
            main([sub, "--help"])
        assert e.value.code == 0
        assert "usage: railwb " + sub in capsys.readouterr().out


@pytest.mark.parametrize("text,where", [
    ("[study]\nspeeds = ['100 mph']\nbogus = 1\n", "study.bogus"),
    ("[[controllers]]\ntype = 'relative_steering'\neps = [1, 2]\n", "controllers[0].eps"),
    ("[[controllers]]\ntype = 'none'\n[[controllers]]\ntype = 'magic'\n", "controllers[1].type"),
    ("[vehicle]\npreset = 'thesis_baseline'\noverrides = { I_b = '3 kg' }\n", "vehicle.overrides.I_b"),
    ("[[models]]\ncarbody = 'lmb'\n", "models[0].carbody"),
    ("[study]\nspeeds = ['-5 mph']\n", "study.speeds[0]"),
    ("[vehicle]\npreset = 'nope'\n", "vehicle.preset"),
    ("[[controllers]]\ntype = 'none'\ntrucks = ['bogie']\n", "controllers[0].trucks[0]"),
    ("[[controllers]]\ntype = 'passive_asymmetric'\nsigma_k = 0.2\nsigma_b = 0.5\nl_k = 'abc'\n", "controllers[0].l_k"),
    ("[[controllers]]\ntype = 'gains'\ngains = { D1 = 'abc' }\n", "controllers[0].gains.D1"),
])
@pytest.mark.parametrize("sub", ["stability", "asd", "margins", "report", "sweep"])
def test_bad_study_file(tmp_path, capsys, text, where, sub):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    extra = {"report": ["-o", str(tmp_path / "out")], "sweep": ["--values", "0:1:2"]}.get(sub, [])
    code, out, err = run(capsys, sub, str(path), *extra)
    assert code == 2
    assert err.startswith(f"railwb: error: {path}: {where}: ")
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()
    with pytest.raises(StudyError, match=re.escape(f"{path}: {where}: ")):
        main([sub, str(path), "--debug", *extra])


@pytest.mark.parametrize("argv,words", [
    (["asd", "-n", "0"], "argument -n: expected a whole number of frequencies >= 2, got '0'"),
    (["asd", "-n", "-5"], "argument -n: expected a whole number of frequencies >= 2, got '-5'"),
    (["asd", "-n", "3e7"], "argument -n: expected a whole number of frequencies >= 2, got '3e7'"),
    (["asd", "-n", "30000000"], "asd -n 30000000 frequencies × 3 speeds: 90,000,000 points exceeds the limit"),
    (["asd", "--fmin", "0"], "argument --fmin: expected a finite frequency > 0 in Hz, got '0'"),
    (["asd", "--fmin", "-1"], "argument --fmin: expected a finite frequency > 0 in Hz, got '-1'"),
    (["asd", "--fmax", "inf"], "argument --fmax: expected a finite frequency > 0 in Hz, got 'inf'"),
    (["asd", "--fmin", "5", "--fmax", "1"], "--fmin 5 Hz / --fmax 1 Hz: expected --fmin below --fmax"),
    (["asd", "--location", "zz"], "--location 'zz': expected an acceleration output"),
    (["asd", "--location", "y_c"], "--location 'y_c': expected an acceleration output"),
    (["asd", "--design", "99"], "--design '99': expected an index 0–13"),
    (["sweep", "--values", "0:1"], "--values '0:1': expected LOW:HIGH:COUNT"),
    (["sweep", "--values", "0:1:1e8"], "--values '0:1:1e8': 100,000,000 points exceeds the limit of 100,000"),
    (["sweep", "--values", "nan:1:3"], "--values 'nan:1:3': LOW and HIGH must be finite numbers"),
    (["sweep", "--values", "0:1:2.5"], "--values '0:1:2.5': COUNT must be a whole number >= 2"),
    (["sweep", "--values", "0:1:3", "--speeds", "0:100:5"], "--speeds '0:100:5': speeds must be > 0 m/s"),
    (["sweep", "--values", "0:1:3", "--param", "bogus"], "--param 'bogus': expected a VehicleParams field"),
    (["sweep", "--values", "0:1:3", "--speed", "80"], "--values2 and --speed belong to a two-parameter map"),
    (["sweep", "--values", "1e6:2e6:3", "--param2", "f", "--values2", "1e7:2e7:3", "--speed", "-5"],
     "argument --speed: expected a speed > 0 in m/s or with its unit (e.g. '100 mph'), got '-5'"),
    (["sweep", "--values", "1e6:2e6:3", "--param2", "nope", "--values2", "1:2:3", "--speed", "80"],
     "--param2 'nope': expected a VehicleParams field"),
    (["stability", "missing.toml"], "missing.toml: no such study file"),
    (["bogus"], "argument command: invalid choice: 'bogus'"),
])
def test_bad_options_give_one_line_naming_the_option(capsys, argv, words):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert err.startswith("railwb: error: ") and words in err and len(err.strip().splitlines()) == 1, err


@pytest.mark.parametrize("argv", [["--debug", "stability", "--design", "99"],
                                  ["stability", "--design", "99", "--debug"]])
def test_debug_anywhere_shows_the_traceback(argv):
    with pytest.raises(ValueError, match=r"--design '99': expected an index"):
        main(argv)


def test_ctrl_c_and_warnings_are_one_line(capsys, monkeypatch, tmp_path):
    import workbench.app.cli as cli

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "cmd_stability", interrupted)
    code, _, err = run(capsys, "stability")
    assert code == 130 and err == "railwb: interrupted (SIGINT)\n"
    monkeypatch.undo()
    p = tmp_path / "kb.toml"
    p.write_text("[vehicle]\npreset = 'thesis_baseline'\noverrides = { K_b = 1e12 }\n")
    code, out, err = run(capsys, "stability", str(p))
    assert code == 0 and err.count("\n") == 1
    assert err.startswith(f"railwb: warning: {p}: vehicle: K_b = 1e+12 N*m is outside rail practice")


def test_example_studies_parse(example_studies):
    """Every example study but the SLOW_EXAMPLES (conftest.py: loaded by the slow test below)
    reads from its file and has designs (the files are read once, by the session fixture)."""
    assert set(example_studies) == {p.name for p in EXAMPLES.glob("*.toml")} - set(SLOW_EXAMPLES)
    for name, study in example_studies.items():
        assert study.designs, name


@pytest.mark.slow
def test_slow_example_studies_parse():
    for name in SLOW_EXAMPLES:
        study = load_study(EXAMPLES / name)
        assert {d.synthesis.method for d in study.designs if d.synthesis is not None} >= {"fixed", "scheduled"}


def test_a_child_killed_before_it_resets_the_handler_ends_quietly(capfd):
    """A forked child (a SLICOT call) inherits railwb's SIGTERM handler until it installs its
    own; SIGTERM in that window ends it with status 143 and no traceback (issue 16, 10)."""
    import multiprocessing as mp
    import time

    from workbench.app.cli_support import interrupts_as_exceptions
    with interrupts_as_exceptions():
        proc = mp.get_context("fork").Process(target=time.sleep, args=(30,))
        proc.start()
        time.sleep(0.3)
        proc.terminate()
        proc.join(10)
    assert proc.exitcode == 143
    assert "Traceback" not in capfd.readouterr().err
