"""The railwb command line: every subcommand on the default study and on bad input."""
import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

import plants
import workbench
from workbench.cli import main
from workbench.study import DEFAULT_STUDY, StudyError, load_study

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
MPH = 0.44704


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_default_study_file_equals_embedded():
    doc = tomllib.loads((EXAMPLES / "default_study.toml").read_text())
    assert doc == DEFAULT_STUDY


def test_presets(capsys):
    code, out, _ = run(capsys, "presets", "--json")
    data = json.loads(out)
    assert code == 0 and data["vehicles"]["thesis_baseline"]["K_b"] == plants.thesis_baseline().K_b


def test_stability_json_matches_api(capsys):
    code, out, _ = run(capsys, "stability", "--json", "--design", "0")
    assert code == 0
    data = json.loads(out)[0]
    cs = workbench.critical_speeds(dict(params=plants.thesis_baseline()), (1.0, 150.0))
    assert data["critical_speeds"]["crossings"][0]["speed_m_s"] == pytest.approx(cs.crossings[0].speed_m_s)
    md = workbench.least_damped(plants.build(plants.thesis_baseline(), speed=100 * MPH))
    assert data["speeds"][0]["least_damped"]["damping_ratio"] == pytest.approx(md.damping_ratio)


def test_asd_json_matches_api(capsys):
    code, out, _ = run(capsys, "asd", "--json", "--design", "1", "-n", "800")
    assert code == 0
    data = json.loads(out)[0]
    study = load_study()
    asd = workbench.acceleration_psd(study.designs[1].family, np.logspace(-1, 2, 800), study.speeds)
    f, p = asd.peak((0.3, 5.0))
    np.testing.assert_allclose(data["peak_hz"], f)
    np.testing.assert_allclose(data["peak_g2_per_hz"], p, rtol=1e-12)


def test_sweep_and_margins(capsys):
    code, out, _ = run(capsys, "sweep", "--json", "--design", "1", "--param", "eps1",
                       "--values", "0:2:3", "--speeds", "60:100:41")
    assert code == 0
    b = json.loads(out)[0]["boundary"]
    cs = workbench.critical_speeds(dict(params=plants.thesis_baseline(), eps=(1, 0, 0)), (60, 100))
    lo, hi = b[1]["changes"][0]["between"]
    assert lo <= cs.crossings[0].speed_m_s <= hi
    code, out, _ = run(capsys, "sweep", "--json", "--design", "0", "--param", "K_b", "--values",
                       "1e6:8e6:8", "--param2", "f", "--values2", "6e6:2e7:8", "--speed", "80")
    assert code == 0 and json.loads(out)[0]["param2"] == "f"
    code, out, _ = run(capsys, "margins", "--json", "--design", "1")
    m = json.loads(out)[0]["margins"][0]
    api = workbench.loop_margins(dict(params=plants.thesis_baseline(), eps=(1, 0, 0)), 100 * MPH, "T_bc")
    assert code == 0 and m["gain_margin_upper"] == pytest.approx(api.gain_margin_upper)
    code, out, _ = run(capsys, "margins", "--design", "0")
    assert code == 0 and "passive" in out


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
    ("[vehicle]\npreset = 'thesis_baseline'\noverrides = { I_b = '3 kg' }\n", "I_b"),
    ("[[models]]\ncarbody = 'lmb'\n", "models[0].carbody"),
    ("[study]\nspeeds = ['-5 mph']\n", "study.speeds[0]"),
    ("[vehicle]\npreset = 'nope'\n", "vehicle.preset"),
])
@pytest.mark.parametrize("sub", ["stability", "asd", "margins", "report", "sweep"])
def test_bad_study_file(tmp_path, capsys, text, where, sub):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    extra = {"report": ["-o", str(tmp_path / "out")], "sweep": ["--values", "0:1:2"]}.get(sub, [])
    code, out, err = run(capsys, sub, str(path), *extra)
    assert code == 2
    assert err.startswith("railwb: error: ") and str(path) in err and where in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()
    with pytest.raises(StudyError):
        main([sub, str(path), "--debug", *extra])


def test_bad_arguments_exit_nonzero(capsys):
    code, _, err = run(capsys, "sweep", "--values", "0:1", "--design", "0")
    assert code == 2 and "LOW:HIGH:COUNT" in err
    code, _, err = run(capsys, "asd", "--design", "99")
    assert code == 2 and "--design" in err
    code, _, err = run(capsys, "stability", "missing.toml")
    assert code == 2 and "no such study file" in err


def test_example_studies_parse():
    for path in EXAMPLES.glob("*.toml"):
        study = load_study(path)
        assert study.designs
