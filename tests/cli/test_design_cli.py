"""``railwb design``: the designed controllers of a study with their re-checked facts and,
for whole-range designs, their certificates; ``-o`` writes controller files that reload to
the same matrices."""
import json

import numpy as np
import pytest

from controllers.io import load_controller
from workbench.cli import main

STUDY = """[study]
speeds = ["100 mph"]
speed_range = ["1 ft/s", "600 ft/s"]
certify_range = ["10 ft/s", "600 ft/s"]
[[models]]
carbody = "lmo"
[[controllers]]
type = "loop_shaping"
[[controllers]]
type = "fixed"
name = "whole-range fixed"
"""


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    d = tmp_path_factory.mktemp("design")
    (d / "s.toml").write_text(STUDY)
    import contextlib
    import io
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["design", str(d / "s.toml"), "--json", "-o", str(d / "out")])
    return code, json.loads(buf.getvalue()), d / "out"


def test_whole_range_design_carries_its_certificate(result):
    """The fixed law's vertex certificate over certify_range, re-checked (margin above the
    threshold) and its dense grid stable: the same facts the report prints."""
    code, data, _ = result
    assert code == 0
    fixed = next(r for r in data if r["method"] == "fixed")
    c = fixed["certificates"]["vertex_lmi"]
    assert c["certified"] and c["min_margin"] > c["threshold"]
    assert c["speed_range_m_s"] == pytest.approx([3.048, 182.88])
    ls = next(r for r in data if r["method"] == "loop_shaping")
    assert "certificates" not in ls                 # a single-speed design is not claimed whole-range


def test_written_files_reload_to_the_listed_controller(result):
    _, data, out = result
    for rec in data:
        K = load_controller(out / rec["file"])
        assert list(K.input_labels) == rec["inputs"] and list(K.output_labels) == rec["outputs"]
        assert K.nstates == rec["states"]
        assert np.all(np.isfinite(K.D))
