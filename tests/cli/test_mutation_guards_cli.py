"""Guard for a point of this session's changes that a fresh mutation run (issue 20) found
unguarded: ``railwb design`` states a design's loop margins at the design's own speed."""
import json

import numpy as np
import pytest

import plants
from workbench.app.cli import main
from conftest import MPH

STUDY = """[study]
speeds = ["100 mph"]
sections = ["stability"]
[[models]]
carbody = "lmo"
truck = "rc"
[[controllers]]
type = "h2"
design_speed = "150 mph"
"""


def _direct(L, w):
    A, B, C, D = (np.asarray(x, float) for x in (L.A, L.B, L.C, L.D))
    return (C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B))[0, 0] + D[0, 0]


def test_design_margins_are_at_the_designs_own_speed(tmp_path, capsys):
    """An H2 design at 150 mph in a study whose first speed is 100 mph: the margins are
    stated at 150 mph, and the PM's crossover ω is a gain crossover |L(jω)| = 1 of the loop
    broken at T_bc at 150 mph (a direct solve, 1e-6), not of the 100 mph loop."""
    from workbench.analysis.margins import broken_loop
    (tmp_path / "s.toml").write_text(STUDY)
    assert main(["design", str(tmp_path / "s.toml"), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    m = data[0]["margins"]
    assert m["speed_m_s"] == pytest.approx(150 * MPH, rel=1e-12)
    w = m["loops"]["T_bc"]["phase_margin_freq"]
    assert isinstance(w, float) and w > 0
    K = _design_controller(tmp_path)
    fam = dict(params=plants.thesis_baseline(), carbody="lmo", truck="rc", controller=K)
    at = {v: abs(_direct(broken_loop(fam, v * MPH, "T_bc")[0], w)) for v in (100, 150)}
    assert at[150] == pytest.approx(1.0, abs=1e-6)
    assert abs(at[100] - 1.0) > 1e-3                   # another speed's loop: not a crossover there
    assert main(["design", str(tmp_path / "s.toml")]) == 0
    assert "margins at 150 mph" in capsys.readouterr().out


def _design_controller(tmp_path):
    from workbench.app.study import load_study
    return load_study(tmp_path / "s.toml").designs[0].synthesis.controller
