"""Critical speeds of the thesis baseline (THESIS_NOTES §3 claims 1–3)."""
import numpy as np
import pytest

import workbench
from conftest import FT


def test_rc_lmo_loses_stability_at_294_ft_s(baseline):
    cs = workbench.critical_speeds(dict(params=baseline, carbody="lmo"), (1 * FT, 1000 * FT))
    assert cs.stable_at_start
    assert [c.direction for c in cs.crossings][0] == "loses"
    assert cs.first_loss / FT == pytest.approx(294, rel=0.02)      # §4.1, §8.1 (±2 %)


def test_rc_rpb_loses_stability_at_280_ft_s(baseline):
    cs = workbench.critical_speeds(dict(params=baseline, carbody="rpb"), (1 * FT, 1000 * FT))
    assert cs.stable_at_start
    assert cs.first_loss / FT == pytest.approx(280, rel=0.03)      # §9.2 (±3 %)


@pytest.mark.parametrize("carbody", ["lmo", "rpb"])
def test_riw_stable_at_every_speed(riw_baseline, carbody):
    fam = dict(params=riw_baseline, carbody=carbody, truck="riw")
    cs = workbench.critical_speeds(fam, (1 * FT, 1000 * FT))
    assert cs.stable_at_start and not cs.crossings
    # and strictly: every pole in the left half-plane on a fine grid
    V = np.linspace(1 * FT, 1000 * FT, 2000)
    assert np.all(workbench.spectral_abscissa(workbench.as_model(fam), V) < 0)
