"""Study files: every error names the file and the key path, designs are what the file
says (never silently none or one), values may carry units, warnings name the key too."""
import re

import pytest

import plants
from plants import PlausibilityWarning
from workbench.app.study import StudyError, load_study

S = 14.593902937206364 * 0.0254**2          # 1 slug·in² in kg·m², typed here


def _write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_bytes(text) if isinstance(text, bytes) else p.write_text(text)
    return p


@pytest.mark.parametrize("text,where,words", [
    ("", "", "the study file is empty"),
    ("# only a comment\n", "", "the study file is empty"),
    ("[[controllers]]\ntype = 'none'\ntrucks = ['bogie']\n", "controllers[0].trucks[0]", "unknown truck 'bogie'"),
    ("[[controllers]]\ntype = 'none'\ntrucks = 'riw'\n", "controllers[0].trucks", "expected a non-empty list of truck names"),
    ("[[controllers]]\ntype = 'none'\ntrucks = []\n", "controllers[0].trucks", "expected a non-empty list"),
    ("[[controllers]]\ntype = 'none'\ntrucks = ['riw']\n", "controllers", "the study has no designs"),
    ("[[controllers]]\ntype = 'none'\ncarbodies = ['bogie']\n", "controllers[0].carbodies[0]",
     "unknown carbody 'bogie'"),
    ("[[models]]\ncarbody = 'lmo'\n[[controllers]]\ntype = 'none'\ncarbodies = ['rpb']\n", "controllers",
     "the study has no designs"),
    ("[[controllers]]\ntype = 'relative_steering'\neps = '110'\n", "controllers[0].eps", "expected three numbers"),
    ("[[controllers]]\ntype = 'relative_steering'\neps = [1, true, 0]\n", "controllers[0].eps", "eps[1] = True"),
    ("[[controllers]]\ntype = 'relative_steering'\n", "controllers[0].eps", "missing"),
    ("[[controllers]]\ntype = 'none'\neps = [1, 1, 0]\n", "controllers[0].eps", "not a key of a 'none' controller"),
    ("[[controllers]]\ntype = ['none']\n", "controllers[0].type", "['none']: expected one of"),
    ("[[controllers]]\ntype = 'gains'\ngains = [1, 2, 3]\n", "controllers[0].gains", "expected a table of gains"),
    ("[[controllers]]\ntype = 'gains'\ngains = { D1 = 'abc' }\n", "controllers[0].gains.D1", "cannot read 'abc'"),
    ("[[controllers]]\ntype = 'gains'\ngains = { D1 = '3 m' }\n", "controllers[0].gains.D1", "has dimension [length]"),
    ("[[controllers]]\ntype = 'gains'\ngains = { D20 = 1.0 }\n", "controllers[0].gains.D20", "unknown gain"),
    ("[[controllers]]\ntype = 'passive_asymmetric'\nsigma_k = 0.25\nsigma_b = 0.5\nl_k = 'abc'\n",
     "controllers[0].l_k", "cannot read 'abc' as a quantity"),
    ("[[controllers]]\ntype = 'passive_asymmetric'\nsigma_k = '0.25'\nsigma_b = 0.5\n",
     "controllers[0].sigma_k", "expected a number, got '0.25'"),
    ("[[controllers]]\ntype = 'passive_asymmetric'\nsigma_k = -0.25\nsigma_b = 0.5\n",
     "controllers[0]", "sigma_k = -0.25: must be >= 0"),
    ("[vehicle]\npreset = 'thesis_baseline'\noverrides = { l_k = 'abc' }\n", "vehicle.overrides.l_k", "unknown parameter"),
    ("[vehicle]\npreset = 'thesis_baseline'\noverrides = { h = 'abc' }\n", "vehicle.overrides.h", "cannot read 'abc'"),
    ("[vehicle]\npreset = 3\n", "vehicle.preset", "unknown preset 3"),
    ("[study]\nname = 3\n", "study.name", "expected a non-empty string, got 3"),
    ("[study]\nsections = 'asd'\n", "study.sections", "expected a list of section names"),
    ("[study]\nspeeds = '100 mph'\n", "study.speeds", "expected a non-empty list of speeds"),
    ("[study]\nspeeds = [0]\n", "study.speeds[0]", "speed = 0: must be > 0 m/s"),
    ("[study]\nspeed_range = ['1 m/s', '1e7 m/s']\n", "study.speed_range", "exceeds the limit of 200,000"),
    ("[study]\nspeed_range = ['150 m/s', '1 m/s']\n", "study.speed_range", "expected [low, high] with low < high"),
    ("[[models]]\ncarbody = 'LMO'\n", "models[0].carbody", "'LMO': expected one of ['lmo', 'rpb']"),
    ("[[models]]\ncarbody = 'lmo'\nname = 5\n", "models[0].name", "expected a non-empty string"),
    ("models = 'lmo'\n", "models", "expected a non-empty array of tables"),
    ("[[ride_goals]]\nfile = 'missing.csv'\n", "ride_goals[0].file", "no such ride-goal file"),
    ("ride_goals = 'goal.csv'\n", "ride_goals", "expected an array of tables"),
])
def test_bad_study_names_file_key_path_and_expectation(tmp_path, text, where, words):
    p = _write(tmp_path, text)
    with pytest.raises(StudyError) as exc:
        load_study(p)
    msg = str(exc.value)
    assert msg.startswith(f"{p}: {where}: " if where else f"{p}: "), msg
    assert words in msg, msg
    assert "\n" not in msg


def test_non_utf8_study_file(tmp_path):
    p = _write(tmp_path, b"[study]\nname = 'caf\xe9'\n")
    with pytest.raises(StudyError, match=re.escape(f"{p}:2: not UTF-8 text (byte 0xe9 at offset 19)")):
        load_study(p)
    with pytest.raises(StudyError, match=re.escape(f"{tmp_path}: is a directory, expected a study file")):
        load_study(tmp_path)


def test_gain_values_with_units_and_default_designs(tmp_path):
    p = _write(tmp_path, "[[controllers]]\ntype = 'gains'\ngains = { D1 = '1e6 N', D3 = '2 kN*s' }\n")
    study = load_study(p)
    assert len(study.designs) == 1                               # one model (RC-LMO) × one controller
    g = study.designs[0].family["gains"]
    assert g["D1"] == 1e6 and g["D3"] == 2000.0 and study.designs[0].name == "RC-LMO, gains D1=1e+06, D3=2000"


def test_trucks_limit_where_a_controller_applies(example_studies):
    """The default study: 6 controllers on 2 RC models, only 'none' on the 2 RIW models
    (examples/default_study.toml, read from the file once per session by the fixture)."""
    names = [d.name for d in example_studies["default_study.toml"].designs]
    assert len(names) == 14 and "RIW-LMO, passive" in names
    assert not [n for n in names if n.startswith("RIW") and "passive" not in n]


def test_implausible_value_warns_with_file_and_key(tmp_path):
    p = _write(tmp_path, "[vehicle]\npreset = 'thesis_baseline'\noverrides = { K_b = 1e300 }\n")
    with pytest.warns(PlausibilityWarning, match=re.escape(f"{p}: vehicle: K_b = 1e+300 N*m is outside rail practice")):
        study = load_study(p)
    assert study.designs[0].family["params"].K_b == 1e300         # a warning, not an error


def test_overrides_in_thesis_units(tmp_path):
    p = _write(tmp_path, "[vehicle]\npreset = 'thesis_baseline'\noverrides = { K_b = '2.098e8 slug*inch**2/s**2' }\n")
    assert load_study(p).designs[0].family["params"].K_b == pytest.approx(2.098e8 * S, rel=1e-12)
    assert plants.thesis_baseline().K_b == pytest.approx(4.196e8 * S, rel=1e-12)
