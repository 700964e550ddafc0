"""The committed thesis replication report: its numbers must not drift from what the
workbench computes now (claims by default; the figures' numbers with -m slow)."""
import json
from pathlib import Path

import numpy as np
import pytest

from workbench.app.report.claims import compute_claims
from workbench.app.report.thesis_figures import FIGURES

REPORT = Path(__file__).resolve().parents[2] / "reports" / "thesis_replication"
#: Relative tolerance for drift.  Critical speeds come from root finding to 0.01 m/s
#: (1e-4 of ~90 m/s), so round-off on another BLAS could move them by that much; any
#: change of the physics moves them far more.
RTOL = 1e-4


@pytest.fixture(scope="module")
def committed():
    return json.loads((REPORT / "numbers.json").read_text())


def _same(now, then, where):
    assert set(now) == set(then), where
    for k in now:
        a, b = now[k], then[k]
        if np.isnan(a) or np.isnan(b):
            assert np.isnan(a) and np.isnan(b), f"{where}.{k}"
        else:
            assert a == pytest.approx(b, rel=RTOL, abs=1e-12), f"{where}.{k}: now {a}, committed {b}"


def test_claims_match_committed_report(committed):
    then = {c["id"]: c for c in committed["claims"]}
    for c in compute_claims():
        _same(c["numbers"], then[c["id"]]["numbers"], f"claim {c['id']}")
        assert c["verdict"] == then[c["id"]]["verdict"]


def test_report_lists_every_claim_and_figure(committed):
    md = (REPORT / "replication.md").read_text()
    assert [c["id"] for c in committed["claims"]] == list(range(1, 18))
    for fid, _ in FIGURES:
        assert f"### Fig. {fid}" in md and (REPORT / "figures" / f"fig-{fid}.png").exists()


@pytest.mark.slow
@pytest.mark.parametrize("fid,fn", FIGURES)
def test_figure_numbers_match_committed_report(committed, fid, fn):
    then = {f["id"]: f for f in committed["figures"]}
    _, numbers, _, _, verdict = fn()
    _same({k: float(v) for k, v in numbers.items()}, then[fid]["numbers"], f"Fig. {fid}")
    assert verdict == then[fid]["verdict"]
