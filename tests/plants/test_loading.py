"""Parameters from mappings and TOML with units: conversions and error messages."""
import re

import pytest

import plants
from plants import ParameterError
from plants.presets import TABLE_3_5

# Exact unit definitions, typed here (not from plants.units): 1 slug = 1 lbf·s²/ft,
# 1 lbf = 0.45359237 kg × 9.80665 m/s², 1 in = 0.0254 m, 1 ft = 0.3048 m.
LBF = 0.45359237 * 9.80665
SLUG = LBF / 0.3048
INCH, FT = 0.0254, 0.3048
#: Table 3-5 converted to SI by hand (the preset strings are not used).
TABLE_3_5_SI = {
    "m_b": 684.05 * SLUG, "m_c": 1300 * SLUG, "I_b": 1.591e6 * SLUG * INCH**2,
    "I_c": 2.112e8 * SLUG * INCH**2, "h": 29.528 * INCH, "k": 1.6667, "r_0": 17.91 * INCH,
    "alpha": 0.025, "L": 25 * FT, "delta_R": 5 * INCH, "K_b": 4.196e8 * SLUG * INCH**2,
    "B_b": 0.0, "K_c": 4.834e4 * SLUG, "B_c": 6.714e3 * SLUG, "K_L": 0.0, "f": 2.896e6 * LBF,
}


def test_mapping_with_units_equals_hand_conversion():
    """pint's conversion of the thesis units against the exact definitions (1e-12: the
    last bits of the floating-point products)."""
    p = plants.params_from_mapping(TABLE_3_5)
    assert p.to_dict().keys() == TABLE_3_5_SI.keys()
    for name, si in TABLE_3_5_SI.items():
        assert getattr(p, name) == pytest.approx(si, rel=1e-12, abs=0.0), name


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
    with pytest.raises(ParameterError, match=r"^I_b: '1.591e6 slug\*inch' has dimension \[length\] \* \[mass\], expected"):
        plants.params_from_mapping({**TABLE_3_5, "I_b": "1.591e6 slug*inch"})


def test_unknown_key_lists_valid_ones():
    with pytest.raises(ParameterError) as exc:
        plants.params_from_mapping({**TABLE_3_5, "K_x": 1.0})
    assert "K_x" in str(exc.value) and "K_b" in str(exc.value) and "m_c" in str(exc.value)


def test_missing_key():
    data = dict(TABLE_3_5)
    del data["f"]
    with pytest.raises(ParameterError, match=r"^f: missing parameter\(s\) \['f'\]"):
        plants.params_from_mapping(data)


def test_unreadable_quantity():
    with pytest.raises(ParameterError, match=r"^h: cannot read '29.5 furlongz' as a quantity"):
        plants.params_from_mapping({**TABLE_3_5, "h": "29.5 furlongz"})


def test_bad_toml(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[vehicle\nm_b = 1")
    with pytest.raises(ParameterError, match=r"bad.toml: not valid TOML"):
        plants.params_from_toml(path)
    with pytest.raises(ParameterError, match=r"none.toml: no such file"):
        plants.params_from_toml(tmp_path / "none.toml")
    path.write_bytes(b"[vehicle]\nm_b = \"684 slug\" # \xe9\n")          # Latin-1, not UTF-8
    with pytest.raises(ParameterError, match=re.escape(f"{path}:2: not UTF-8 text (byte 0xe9")):
        plants.params_from_toml(path)
