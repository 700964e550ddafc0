"""Parameters from mappings and TOML with units: conversions and error messages."""
import pytest

import plants
from plants import ParameterError
from plants.presets import TABLE_3_5


def test_mapping_with_units_equals_preset(baseline):
    assert plants.params_from_mapping(TABLE_3_5) == baseline


def test_bare_numbers_are_si(baseline):
    assert plants.params_from_mapping(baseline.to_dict()) == baseline


def test_overrides_on_a_base(baseline):
    p = plants.params_from_mapping({"K_b": "0 N*m"}, base=baseline)
    assert p.K_b == 0.0 and p.K_c == baseline.K_c


def test_toml_file(tmp_path, baseline):
    lines = ["[vehicle]"] + [
        f'{k} = "{v}"' if isinstance(v, str) else f"{k} = {v}" for k, v in TABLE_3_5.items()
    ]
    path = tmp_path / "v.toml"
    path.write_text("\n".join(lines))
    assert plants.params_from_toml(path) == baseline


def test_wrong_dimension_names_key():
    with pytest.raises(ParameterError, match=r"I_b.*dimension"):
        plants.params_from_mapping({**TABLE_3_5, "I_b": "1.591e6 slug*inch"})


def test_unknown_key_lists_valid_ones():
    with pytest.raises(ParameterError) as exc:
        plants.params_from_mapping({**TABLE_3_5, "K_x": 1.0})
    assert "K_x" in str(exc.value) and "K_b" in str(exc.value) and "m_c" in str(exc.value)


def test_missing_key():
    data = dict(TABLE_3_5)
    del data["f"]
    with pytest.raises(ParameterError, match=r"\bf\b.*missing|missing.*'f'"):
        plants.params_from_mapping(data)


def test_unreadable_quantity():
    with pytest.raises(ParameterError, match="h"):
        plants.params_from_mapping({**TABLE_3_5, "h": "29.5 furlongz"})


def test_bad_toml(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[vehicle\nm_b = 1")
    with pytest.raises(ParameterError, match="bad.toml"):
        plants.params_from_toml(path)
    with pytest.raises(ParameterError, match="no such file"):
        plants.params_from_toml(tmp_path / "none.toml")
