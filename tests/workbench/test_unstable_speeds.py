"""One rule for every stationary-response analysis: at a speed where the vehicle is
unstable no number is computed (NaN, JSON null) and the status says 'unstable (ζ = … at
… Hz)' with the least-damped mode; at the stable speeds the numbers are unchanged."""
import json

import numpy as np
import pytest

import plants
import workbench
from conftest import MPH

#: RC-LMO baseline: V_c ≈ 294 ft/s = 89.6 m/s (thesis §4.1), so 95 m/s is unstable.
STABLE, UNSTABLE = 100 * MPH, 95.0


@pytest.fixture(scope="module")
def fam(baseline):
    return dict(params=baseline)


def _expected_status(baseline, V):
    """From the plant's own poles (not the workbench's modes): the pole of largest real
    part, ζ = −Re λ/|λ|, f = Im λ/2π."""
    lam = plants.build(baseline, speed=V).poles()
    lam = lam[lam.imag >= 0]
    top = lam[np.argmax(lam.real)]
    assert top.real > 0                                   # the premise: unstable here
    return f"unstable (ζ = {-top.real / abs(top):.3g} at {top.imag / (2 * np.pi):.3g} Hz)"


def test_asd_peak_indices_exceedance(baseline, fam, tmp_path):
    f = np.logspace(-1, 2, 800)
    both = workbench.acceleration_psd(fam, f, [STABLE, UNSTABLE])
    alone = workbench.acceleration_psd(fam, f, [STABLE])
    want = _expected_status(baseline, UNSTABLE)
    assert both.stable.tolist() == [True, False] and both.status == ["stable", want]
    assert want.startswith("unstable (ζ = -0.0")                 # negative damping, in words
    np.testing.assert_array_equal(both.psd[0], alone.psd[0])     # the stable row is untouched
    assert np.all(np.isnan(both.psd[1]))
    fp, pp = both.peak((0.3, 5.0))
    assert np.isfinite(fp[0]) and np.isnan(fp[1]) and np.isnan(pp[1])
    ri = workbench.ride_indices(both)
    assert np.isnan(ri.rms_g[1]) and np.isnan(ri.iso_awd_m_s2[1]) and np.isnan(ri.sperling_wz[1])
    assert ri.iso_comfort[1] == want and ri.sperling_comfort[1] == want   # not "not uncomfortable"
    assert ri.rms_g[0] == workbench.ride_indices(alone).rms_g[0]
    d = json.loads(json.dumps(ri.to_dict()))                    # valid JSON: null, not NaN
    assert d["rms_g"][1] is None and d["status"][1] == want and d["stable"] == [True, False]
    goal = tmp_path / "g.csv"
    goal.write_text("# provenance: flat, for the test\nfrequency_hz,psd_g2_per_hz\n0.1,1e-4\n100,1e-4\n")
    ratio, where = workbench.load_ride_goal(goal).exceedance(both)
    assert np.isfinite(ratio[0]) and np.isnan(ratio[1]) and np.isnan(where[1])
    assert json.loads(json.dumps(both.to_dict()))["psd_g2_per_hz"][1][0] is None


def test_tracking_error_no_longer_raises_but_says_unstable(baseline, fam):
    te = workbench.rms_tracking_error(fam, [STABLE, UNSTABLE])
    assert te.rms_inch[0] == pytest.approx(0.14, rel=0.05)       # §4.4
    assert np.isnan(te.rms_m[1]) and te.status[1] == _expected_status(baseline, UNSTABLE)
    assert te.to_dict()["rms_inch"][1] is None


def test_control_power_says_unstable(baseline):
    fam = dict(params=baseline, eps=(1.0, 0.0, 0.0))
    a = workbench.spectral_abscissa(fam, [STABLE, 130.0])
    assert a[0] < 0 < a[1]                                        # premise (direct eigenvalues)
    cp = workbench.control_power(fam, [STABLE, 130.0])
    assert 0 < cp.hp[0] <= 0.6                                    # Fig. 7-8, at 100 mph
    assert np.isnan(cp.watts[1]) and all(np.isnan(v[1]) for v in cp.per_actuator.values())
    assert cp.status[1].startswith("unstable (ζ = -")
    # the frequency grid is shared by the speeds (pole patches of each), so the stable
    # speed's integral moves only within the integration accuracy (1e-4, see the
    # independent-integral test); 1e-6 here
    assert cp.watts[0] == pytest.approx(workbench.control_power(fam, [STABLE]).watts[0], rel=1e-6)


def test_design_summary_prints_the_status_not_numbers(baseline, fam):
    s = workbench.design_summary(fam, [STABLE, UNSTABLE], speed_range=(1.0, 120.0))
    text = s.text()
    assert f"{_expected_status(baseline, UNSTABLE)}: no ride, tracking or power figures" in text
    assert s.rows[1]["status"] == _expected_status(baseline, UNSTABLE) and "rms_g" not in s.rows[1]
    assert "not uncomfortable" not in text.split("at 213 mph")[1]
