"""Ride quality: ASD against the thesis and its asymptotes; weightings; ride goals."""
import numpy as np
import pytest
from scipy.signal import argrelmin

import plants
import workbench
from workbench.analysis.weighting import iso_wd, sperling_lateral, iso_comfort_wording
from conftest import MPH

V100 = 100 * MPH


def test_asd_hunting_peak_near_095_hz(baseline):
    f = np.logspace(-1, 2, 3000)
    asd = workbench.acceleration_psd(plants.build(baseline, speed=V100), f)
    fpk, _ = asd.peak((0.3, 3.0))
    assert 0.9 <= fpk[0] <= 1.0                      # §4.2, Fig. 4-3


def test_asd_units_and_low_frequency_asymptote(baseline):
    """Below the hunting frequency the carbody follows the rail: ASD → LFA = A V ω² (Eq. 4.2.2),
    converted to g²/Hz by 2π/g².  At 0.01 Hz within 0.1 %."""
    f = np.array([0.01, 0.02])
    asd = workbench.acceleration_psd(dict(params=baseline), f, [V100])
    A = 1.2566e-6 * 0.3048
    lfa = A * V100 * (2 * np.pi * f) ** 2 * 2 * np.pi / 9.80665**2
    np.testing.assert_allclose(asd.lfa[0], lfa, rtol=1e-12)
    np.testing.assert_allclose(asd.psd[0], lfa, rtol=1e-3)


def test_high_frequency_envelope_and_nodes(baseline):
    """Eq. 4.2.6 and 4.3.3: at high frequency the ASD touches the HFE at the in-phase
    peaks f = nV/(2kh) = n·17.9 Hz: the ratio rises towards 1 (the terms Eq. 4.2.4 drops
    fall as 1/ω²) and is within 5 % above 85 Hz, 1.5 % at 197 Hz; the ASD never exceeds
    the HFE by more than 3 %; its nodes lie at odd multiples of V/(4kh) = 8.94 Hz."""
    kh = baseline.k * baseline.h
    assert V100 / (4 * kh) == pytest.approx(8.94, rel=5e-4)
    plant = plants.build(baseline, speed=V100)
    inphase = np.arange(3, 12) * V100 / (2 * kh)
    a = workbench.acceleration_psd(plant, inphase)
    ratio = a.psd[0] / a.hfe[0]
    assert np.all(np.diff(ratio) > 0)
    assert np.all(np.abs(1 - ratio[inphase > 85]) < 0.05) and abs(1 - ratio[-1]) < 0.015
    f = np.linspace(20, 140, 60000)
    a = workbench.acceleration_psd(plant, f)
    assert np.all(a.psd[0] <= a.hfe[0] * 1.03)
    minima = f[argrelmin(a.psd[0])[0]]
    nodes = (2 * np.arange(1, 8) + 1) * V100 / (4 * kh)
    for node in nodes:
        assert np.min(np.abs(minima - node)) / node < 0.02
    np.testing.assert_allclose(a.nodes_hz[0][:5], (2 * np.arange(5) + 1) * V100 / (4 * kh))


def test_rpb_ripple_over_lmo_limit_is_one_over_ic_squared(baseline):
    """§9.2: out-of-phase truck forces yaw the body, so at the attachment points the RPB
    ASD exceeds the LMO in-phase limit by 1/Ī_c² = 1.23 (at 60–100 Hz, where truck-level
    in-phase peaks are resolved; 3 %)."""
    f = np.linspace(60, 100, 40000)
    lmo = workbench.acceleration_psd(plants.build(baseline, speed=V100), f)
    rpb = workbench.acceleration_psd(plants.build(baseline, "rpb", speed=V100), f, location="a_c1")
    ratio = rpb.psd[0].max() / lmo.psd[0].max()
    assert ratio == pytest.approx(1 / baseline.normalized_carbody_inertia**2, rel=0.03)


def test_envelope_approximation_limits(baseline):
    """§3.8 / Fig. 4-10: the envelope (τ → 0) agrees with the full ASD at low frequency
    and bounds the in-phase peaks at high frequency."""
    plant = plants.build(baseline, speed=V100)
    f = np.array([0.01, 0.02])
    full = workbench.acceleration_psd(plant, f).psd[0]
    env = workbench.acceleration_psd(plant, f, approximation="envelope").psd[0]
    np.testing.assert_allclose(env, full, rtol=1e-3)
    kh = baseline.k * baseline.h
    fi = np.arange(4, 10) * V100 / (2 * kh)
    np.testing.assert_allclose(workbench.acceleration_psd(plant, fi).psd[0],
                               workbench.acceleration_psd(plant, fi, approximation="envelope").psd[0],
                               rtol=0.03)


def test_iso_wd_against_standard_table():
    """ISO 2631-1:1997 Table 3, W_d (factors ×1000), 1 %."""
    f = np.array([0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 31.5, 80.0])
    table = np.array([853, 1011, 890, 512, 253, 125, 63.2, 21.1]) / 1000
    np.testing.assert_allclose(iso_wd(f), table, rtol=0.01)


def test_sperling_weight_by_hand():
    # B_w(1 Hz) = 0.737·sqrt((1.911 + 0.0625)/((1-0.277)² + (1.563-0.0368)²)) = 0.61308
    # B_w(2 Hz) = 0.737·sqrt((7.644 + 1)/((1-1.108)² + (3.126-0.2944)²))   = 0.76466
    np.testing.assert_allclose(sperling_lateral([1.0, 2.0]), [0.61308, 0.76466], rtol=1e-4)


@pytest.mark.parametrize("mph", [100, 200])
def test_ride_indices_against_brute_force(baseline, mph):
    """RMS, ISO a_w and Sperling W_z against a plain trapezoid on a dense uniform grid
    (plus a dense patch around the least-damped pole).  At 200 mph the RC-LMO is just
    below V_c (ζ ≈ 3e-4): the pole-resolved integration still agrees to 0.1 %, where the
    4,000-point log grid alone would miss most of the resonance."""
    V = mph * MPH
    plant = plants.build(baseline, speed=V)
    asd = workbench.acceleration_psd(plant, np.logspace(-1, 2, 4000))
    idx = workbench.ride_indices(asd)
    lam = workbench.least_damped(plant).pole
    patch = (lam.imag + abs(lam.real) * np.linspace(-200, 200, 200001)) / (2 * np.pi)
    f = np.unique(np.concatenate([np.linspace(0.3, 80, 400001), patch[(patch > 0.3) & (patch < 80)]]))
    G = workbench.acceleration_psd(plant, f).psd[0] * 9.80665**2
    band = lambda lo, hi: (f >= lo) & (f <= hi)
    m = band(0.3, 30)
    assert idx.rms_m_s2[0] == pytest.approx(np.sqrt(np.trapezoid(G[m], f[m])), rel=1e-3)
    m = band(0.5, 80)
    assert idx.iso_awd_m_s2[0] == pytest.approx(np.sqrt(np.trapezoid(G[m] * iso_wd(f[m]) ** 2, f[m])), rel=1e-3)
    m = band(0.5, 30)
    wz = np.trapezoid(G[m] * 1e4 * sperling_lateral(f[m]) ** 2, f[m]) ** (1 / 6.67)
    assert idx.sperling_wz[0] == pytest.approx(wz, rel=1e-3)
    assert idx.rms_g[0] == pytest.approx(idx.rms_m_s2[0] / 9.80665)
    assert idx.iso_comfort[0] == iso_comfort_wording(idx.iso_awd_m_s2[0])


def test_iso_wording_overlaps():
    assert iso_comfort_wording(0.2) == "not uncomfortable"
    assert iso_comfort_wording(0.55) == "a little uncomfortable / fairly uncomfortable"
    assert iso_comfort_wording(3.0) == "extremely uncomfortable"


def test_ride_goal_from_files_and_exceedance(tmp_path, baseline):
    csvp = tmp_path / "goal.csv"
    csvp.write_text("# name: flat test goal\n# provenance: synthetic, for the test only\n"
                    "frequency_hz,psd_g2_per_hz\n0.1,1e-4\n100,1e-4\n")
    goal = workbench.load_ride_goal(csvp)
    assert goal.provenance.startswith("synthetic")
    tomlp = tmp_path / "goal.toml"
    tomlp.write_text('name = "t"\nprovenance = "synthetic"\nfrequency_hz = [1.0, 10.0]\n'
                     'psd_g2_per_hz = [1e-2, 1e-4]\n')
    g2 = workbench.load_ride_goal(tomlp)
    assert g2(np.sqrt(10.0)) == pytest.approx(1e-3, rel=1e-12)   # log-log midpoint
    f = np.logspace(-1, 2, 2000)
    asd = workbench.acceleration_psd(plants.build(baseline, speed=V100), f)
    ratio, where = goal.exceedance(asd)
    fpk, ppk = asd.peak((0.1, 100))
    assert ratio[0] == pytest.approx(ppk[0] / 1e-4) and where[0] == fpk[0]


@pytest.mark.parametrize("text,match", [
    ("frequency_hz,psd_g2_per_hz\n1,1\n2,1\n", r"g.csv: missing '# provenance: …' line"),
    ("# provenance: x\nf,p\n1,1\n", r"g.csv: expected the header 'frequency_hz,psd_g2_per_hz'"),
    ("# provenance: x\nfrequency_hz,psd_g2_per_hz\n2,1\n1,1\n",
     r"g.csv:4: frequency_hz = 1 Hz does not increase \(previous row 2 Hz\)"),
    ("# provenance: x\nfrequency_hz,psd_g2_per_hz\n1,abc\n2,1\n",
     r"g.csv:3: psd_g2_per_hz = 'abc': expected a finite number > 0"),
    ("# provenance: x\nfrequency_hz,psd_g2_per_hz\n1,1e-4\n2,nan\n3,1e-4\n",
     r"g.csv:4: psd_g2_per_hz = 'nan': expected a finite number > 0"),
    ("# provenance: x\nfrequency_hz,psd_g2_per_hz\n1,1e-4\ninf,1e-4\n",
     r"g.csv:4: frequency_hz = 'inf': expected a finite number > 0"),
    ("# provenance: x\nfrequency_hz,psd_g2_per_hz\n1,1e-4,5\n2,1e-4\n",
     r"g.csv:3: expected two values \(frequency_hz, psd_g2_per_hz\), got 3: '1,1e-4,5'"),
    ("# provenance: x\nfrequency_hz,psd_g2_per_hz\n1\n2,1e-4\n", r"g.csv:3: expected two values .*got 1"),
    ("# provenance: x\nfrequency_hz,psd_g2_per_hz\n1,-1e-4\n2,1e-4\n",
     r"g.csv:3: psd_g2_per_hz = '-1e-4': expected a finite number > 0"),
])
def test_ride_goal_errors(tmp_path, text, match):
    """Every bad CSV row is refused with the file, the line and the value (the bug: a
    row of 3 columns was silently re-paired, NaN accepted and ignored)."""
    p = tmp_path / "g.csv"
    p.write_text(text)
    with pytest.raises(plants.ModelError, match=match):
        workbench.load_ride_goal(p)


@pytest.mark.parametrize("body,match", [
    ('frequency_hz = [1.0, nan]\npsd_g2_per_hz = [1e-4, 1e-4]', r"g.toml: frequency_hz\[1\] = nan: expected a finite number > 0"),
    ('frequency_hz = [1.0, 2.0]\npsd_g2_per_hz = [1e-4, inf]', r"g.toml: psd_g2_per_hz\[1\] = inf: expected a finite number > 0"),
    ('frequency_hz = [1.0, 2.0]\npsd_g2_per_hz = [1e-4, "x"]', r"g.toml: psd_g2_per_hz\[1\] = 'x': expected a finite number > 0"),
    ('frequency_hz = [1.0, 2.0, 3.0]\npsd_g2_per_hz = [1e-4, 1e-4]', r"g.toml: ride goal 'g': need >= 2 .*got 3 frequencies and 2 values"),
    ('frequency_hz = 1.0\npsd_g2_per_hz = [1e-4]', r"g.toml: frequency_hz = 1.0: expected an array of numbers"),
])
def test_ride_goal_toml_errors(tmp_path, body, match):
    p = tmp_path / "g.toml"
    p.write_text('provenance = "synthetic"\n' + body + "\n")
    with pytest.raises(plants.ModelError, match=match):
        workbench.load_ride_goal(p)


def test_ride_goal_in_the_api_refuses_nan_and_bad_files(tmp_path):
    with pytest.raises(plants.ModelError, match=r"ride goal 'g': psd_g2_per_hz\[1\] = nan: expected a finite number > 0"):
        workbench.RideGoal("g", "synthetic", [1.0, 2.0], [1e-4, float("nan")])
    p = tmp_path / "latin1.csv"
    p.write_bytes(b"# provenance: caf\xe9\nfrequency_hz,psd_g2_per_hz\n1,1\n2,1\n")
    with pytest.raises(plants.ModelError, match=r"latin1.csv:1: not UTF-8 text \(byte 0xe9"):
        workbench.load_ride_goal(p)
    with pytest.raises(plants.ModelError, match=r"none.csv: no such ride-goal file"):
        workbench.load_ride_goal(tmp_path / "none.csv")


def test_ride_indices_do_not_depend_on_the_plotted_band(baseline):
    """The indices are integrated on their own grid over their fixed bands: an ASD
    computed only over 1–3 Hz (which covers none of the bands) gives the indices of the
    full 0.1–100 Hz ASD, within the trapezoid accuracy of the two grids (1e-4)."""
    plant = plants.build(baseline, speed=V100)
    wide = workbench.ride_indices(workbench.acceleration_psd(plant, np.logspace(-1, 2, 2000)))
    narrow = workbench.ride_indices(workbench.acceleration_psd(plant, np.linspace(1.0, 3.0, 50)))
    for key in ("rms_m_s2", "iso_awd_m_s2", "sperling_wz"):
        assert getattr(narrow, key)[0] == pytest.approx(getattr(wide, key)[0], rel=1e-4)
    assert narrow.band_hz == (0.3, 30.0) and narrow.iso_band_hz == (0.5, 80.0)
