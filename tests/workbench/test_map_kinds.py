"""stability_map dispatches to one entry per map kind (speed_map, plane_map) that share the
solve and the adaptive boundary refinement: the same maps either way."""
import numpy as np

import workbench
from workbench.analysis.maps import plane_map, speed_map


def _same(a, b):
    assert np.array_equal(a.abscissa, b.abscissa, equal_nan=True) and np.array_equal(a.stable, b.stable)
    assert (a.param, a.mode, a.evaluated, a.param2) == (b.param, b.mode, b.evaluated, b.param2)


def test_entries_per_kind_equal_the_public_entry(baseline):
    fam = dict(params=baseline, carbody="lmo")
    v, sp = np.linspace(0.0, 3.0, 5), np.linspace(1.0, 250.0, 40)
    kb, f = baseline.K_b * np.linspace(0.3, 2.0, 6), baseline.f * np.linspace(0.5, 1.5, 7)
    for mode in ("full", "adaptive"):
        _same(speed_map(fam, "eps1", v, sp, mode=mode, coarse=4, progress=False),
              workbench.stability_map(fam, "eps1", v, sp, mode=mode, coarse=4, progress=False))
        _same(plane_map(dict(params=baseline), "K_b", kb, "f", f, [80.0], mode=mode, coarse=2, progress=False),
              workbench.stability_map(dict(params=baseline), "K_b", kb, [80.0], param2="f", values2=f,
                                      mode=mode, coarse=2, progress=False))
