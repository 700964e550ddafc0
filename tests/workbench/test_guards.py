"""Guards at the public entries of the workbench: one speed parser everywhere (strings with
units accepted, ≤ 0 / NaN refused), monotonic grids, frequency bands, positive inputs,
ε sweeps that keep the family's gains, and caps on the work size."""
import re

import numpy as np
import pytest

import plants
import workbench
from plants import ModelError, ParameterError
from plants import validation
from plants.validation import GridSizeError
from conftest import FT, MPH

F = np.logspace(-1, 2, 400)


@pytest.fixture(scope="module")
def fam(baseline):
    return dict(params=baseline)


# -- one speed parser at every entry ---------------------------------------------------
ENTRIES = {
    "acceleration_psd": lambda fam, V: workbench.acceleration_psd(fam, F, V).psd,
    "rms_tracking_error": lambda fam, V: workbench.rms_tracking_error(fam, V).rms_m,
    "control_power": lambda fam, V: workbench.control_power(dict(fam, eps=(1, 0, 0)), V, n_freq=500).watts,
    "steady_curving": lambda fam, V: workbench.steady_curving(fam, V).yR[""],
    "spectral_abscissa": lambda fam, V: workbench.spectral_abscissa(fam, V),
    "root_locus(speed)": lambda fam, V: workbench.root_locus(fam, "speed", V).poles,
    "root_locus(eps1)": lambda fam, V: np.concatenate([workbench.root_locus(fam, "eps1", [0, 1], speed=v).poles.ravel()
                                                       for v in V]),
    "design_summary": lambda fam, V: np.array([r["speed_m_s"] for r in workbench.design_summary(fam, V).rows]),
}


@pytest.mark.parametrize("entry", ENTRIES)
def test_speeds_with_units_give_the_numbers_of_si_speeds(fam, entry):
    got = ENTRIES[entry](fam, ["100 mph", "60 ft/s"])
    want = ENTRIES[entry](fam, [100 * MPH, 60 * FT])
    np.testing.assert_allclose(got, want, rtol=1e-12)


@pytest.mark.parametrize("entry", ENTRIES)
@pytest.mark.parametrize("bad,index,shown,rule", [
    ([-10.0, 20.0], 0, "-10.0", "must be > 0 m/s"), ([20.0, 0.0], 1, "0.0", "must be > 0 m/s"),
    ([20.0, float("nan")], 1, "nan", "must be finite"), (["-5 mph", 20.0], 0, "'-5 mph'", "must be > 0 m/s"),
])
def test_bad_speeds_are_refused_at_every_entry(fam, entry, bad, index, shown, rule):
    """The message names the argument and index (or ``speed`` for a single speed), the
    value as given and the rule."""
    if entry == "root_locus(eps1)":                     # one speed= per call
        where = "speed"
    else:
        where = {"root_locus(speed)": "values (speeds)"}.get(entry, "speeds") + f"[{index}]"
    with pytest.raises(ParameterError, match=re.escape(f"{where} = {shown}: {rule}")):
        ENTRIES[entry](fam, bad)


def test_least_damped_of_a_family_needs_a_speed(baseline, fam):
    with pytest.raises(ModelError, match=r"least_damped: expected a plants.Plant, or a plant family with speed="):
        workbench.least_damped(fam)
    a = workbench.least_damped(fam, speed="100 mph")
    b = workbench.least_damped(plants.build(baseline, speed=100 * MPH))
    assert a == b and a.frequency_hz == pytest.approx(0.927, abs=5e-4)   # README quickstart


def test_critical_speed_range_is_checked(fam):
    with pytest.raises(ModelError, match=r"speed_range = '1:150': expected \(V_min, V_max\)"):
        workbench.critical_speeds(fam, "1:150")
    with pytest.raises(ModelError, match=r"expected V_min < V_max"):
        workbench.critical_speeds(fam, ("150 m/s", "1 m/s"))
    with pytest.raises(ParameterError, match=r"speed_range\[0\] = 0: must be > 0 m/s"):
        workbench.critical_speeds(fam, (0, 150))
    with pytest.raises(ModelError, match=r"grid_step = -1: must be > 0 \(m/s\)"):
        workbench.critical_speeds(fam, (1, 150), grid_step=-1)
    cs = workbench.critical_speeds(fam, ("1 m/s", "500 ft/s"))
    assert cs.first_loss / FT == pytest.approx(294, rel=0.02)               # §4.1


# -- grids: descending is sorted, anything else refused ---------------------------------
def test_descending_speed_grid_keeps_loses_and_regains_right(baseline):
    """RPB with ε = (1, 1, 0): loses, regains, loses as speed rises (§9.4).  The same map
    on a descending grid must say the same; each cell's direction is checked against the
    plant's own poles at the cell's two speeds."""
    fam = dict(params=baseline, carbody="rpb", eps=(1.0, 1.0, 0.0))
    up = np.linspace(1.0, 240.0, 120)
    a = workbench.stability_map(fam, "K_b", [baseline.K_b], up)
    b = workbench.stability_map(fam, "K_b", [baseline.K_b], up[::-1])
    assert a.boundary_speeds(0) == b.boundary_speeds(0)
    assert [d for _, _, d in b.boundary_speeds(0)] == ["loses", "regains", "loses"]
    g = controllers_steering(baseline, (1.0, 1.0, 0.0))
    for lo, hi, d in b.boundary_speeds(0):
        below, above = (plants.build(baseline, "rpb", speed=v, gains=g).poles().real.max() for v in (lo, hi))
        assert (below < 0 < above) if d == "loses" else (above < 0 < below)


def controllers_steering(p, eps):
    """Eqs. 7.1.4–7.1.6 typed here: D1 = D2 = ε1·4fhα/r0, D3 = D4 = 0.1 s·ε2·(…), D5 = D6 = 0.01 s²·ε3·(…)."""
    s = 4 * p.f * p.h * p.alpha / p.r_0
    return {"D1": eps[0] * s, "D2": eps[0] * s, "D3": 0.1 * eps[1] * s, "D4": 0.1 * eps[1] * s,
            "D5": 0.01 * eps[2] * s, "D6": 0.01 * eps[2] * s}


@pytest.mark.parametrize("call,match", [
    (lambda fam: workbench.stability_map(fam, "K_b", [1e6, 2e6], [10.0, 30.0, 20.0]),
     "speeds: expected a strictly increasing (or decreasing) grid; speeds[1] = 30.0 is followed by 20.0"),
    (lambda fam: workbench.stability_map(fam, "K_b", [1e6, 1e6], [10.0, 20.0]),
     "values of 'K_b': expected a strictly increasing (or decreasing) grid; values of 'K_b'[0] = 1000000.0"),
    (lambda fam: workbench.stability_map(fam, "K_b", [1e6], [10.0]),
     "speeds: expected at least 2 speeds, got 1"),
    (lambda fam: workbench.root_locus(fam, "speed", [10.0, 5.0, 20.0]),
     "values (speeds): expected a strictly increasing (or decreasing) grid"),
    (lambda fam: workbench.acceleration_psd(fam, [1.0, 3.0, 2.0], [40.0]),
     "frequency_hz: expected a strictly increasing (or decreasing) grid"),
    (lambda fam: workbench.acceleration_psd(fam, [0.0, 1.0], [40.0]),
     "frequency_hz[0] = 0.0: frequencies must be > 0 Hz"),
    (lambda fam: workbench.stability_map(fam, "K_x", [1e6, 2e6], [10.0, 20.0]),
     "parameter 'K_x': expected a VehicleParams field"),
    (lambda fam: workbench.stability_map(fam, "K_b", [1e6, 2e6], [40.0], param2="f"),
     "stability_map: param2 = 'f' needs values2"),
    (lambda fam: workbench.stability_map(fam, "K_b", [1e6, 2e6], [40.0, 50.0], values2=[1, 2]),
     "stability_map: values2 given without param2"),
])
def test_bad_grids_are_refused(fam, call, match):
    with pytest.raises(ModelError, match=re.escape(match)):
        call(fam)


# -- bands and positive inputs ------------------------------------------------------------
@pytest.mark.parametrize("band", [(30.0, 0.3), (1.0, 1.0), (0.0, 5.0), (-1.0, 5.0), "0.3-30", (1.0,)])
def test_reversed_or_empty_bands_are_refused(fam, band):
    asd = workbench.acceleration_psd(fam, F, [40.0])
    pat = r"band_hz = .*: expected (0 < low < high \(Hz\); a reversed or zero-width band|\(low, high\) in Hz)"
    with pytest.raises(ModelError, match=pat):
        workbench.ride_indices(asd, band_hz=band)
    with pytest.raises(ModelError, match=pat):
        asd.peak(band)
    with pytest.raises(ModelError, match=pat):
        workbench.control_power(dict(fam, eps=(1, 0, 0)), [40.0], band_hz=band)


@pytest.mark.parametrize("call", [
    lambda fam: workbench.acceleration_psd(fam, F, [40.0], roughness=-1e-6),
    lambda fam: workbench.rms_tracking_error(fam, [40.0], roughness=-1e-6),
    lambda fam: workbench.control_power(dict(fam, eps=(1, 0, 0)), [40.0], roughness=-1e-6),
    lambda fam: workbench.rail_psd([1.0], 40.0, roughness=-1e-6),
])
def test_negative_roughness_is_refused(fam, call):
    with pytest.raises(ModelError, match=r"roughness = -1e-06: must be > 0 \(m\)"):
        call(fam)


def test_roughness_with_units_and_the_psd_scales_with_it(fam):
    """Φ = A·V/ω² (Eq. 3.11.1): the ASD is proportional to A."""
    a = workbench.acceleration_psd(fam, F, [40.0], roughness="1.2566e-6 ft").psd
    b = workbench.acceleration_psd(fam, F, [40.0], roughness=2 * 1.2566e-6 * FT).psd
    np.testing.assert_allclose(b, 2 * a, rtol=1e-12)


def test_frequencies_outside_the_computed_range_are_refused(fam):
    """Outside 1e-6–1e4 Hz ω² under- or overflows against the rail PSD A·V/ω² (and the
    wheelbase nodes of a 1e12 Hz grid do not fit in memory): refused, not inf/NaN."""
    with pytest.raises(ModelError, match=re.escape("frequency_hz[0] = 1e-300 Hz: outside 1e-06–10000 Hz")):
        workbench.acceleration_psd(fam, [1e-300, 1.0], [40.0])
    with pytest.raises(ModelError, match=re.escape("frequency_hz[1] = 1000000000000.0 Hz: outside 1e-06–10000 Hz")):
        workbench.acceleration_psd(fam, [1.0, 1e12], [40.0])
    with pytest.raises(ModelError, match=r"band_hz = \(0.3, 1000000.0\): outside 1e-06–10000 Hz"):
        workbench.ride_indices(workbench.acceleration_psd(fam, F, [40.0]), band_hz=(0.3, 1e6))


def test_plant_level_inputs(baseline):
    plant = plants.build(baseline, "rpb", speed=40.0)
    with pytest.raises(ModelError, match=r"omega: expected frequencies in rad/s \(numbers\), got 'x'"):
        plant.frequency_response("x")
    with pytest.raises(ModelError, match=r"omega: expected a 1-D array of finite frequencies in rad/s"):
        plant.frequency_response([1.0, float("nan")])
    with pytest.raises(ModelError, match=r"rho = 'x': expected a number"):
        plant.carbody_acceleration_at("x")
    with pytest.warns(plants.PlausibilityWarning, match=r"rho = 1e\+09: a point 1e\+09·L from the carbody centre is beyond"):
        plant.carbody_acceleration_at(1e9)


@pytest.mark.parametrize("n", [0, 1, -5, 2.5, True])
def test_power_frequency_count(fam, n):
    with pytest.raises(ModelError, match=re.escape(f"n_freq = {n!r}: expected a whole number >= 2")):
        workbench.control_power(dict(fam, eps=(1, 0, 0)), [40.0], n_freq=n)


def test_power_and_root_locus_sizes_are_checked_before_the_work(fam):
    with pytest.raises(GridSizeError, match=r"control_power: n_freq = 1,000,000,000 × 1 speeds"):
        workbench.control_power(dict(fam, eps=(1, 0, 0)), [40.0], n_freq=10**9)
    with pytest.raises(ModelError, match=r"refine = 100: expected a whole number >= 0 and <= 20"):
        workbench.root_locus(fam, "K_b", [1e6, 2e6], speed=40.0, refine=100)


def test_rtol_and_doublings_of_the_tracking_integral(fam):
    with pytest.raises(ModelError, match=r"rtol = 0.5: expected a relative accuracy below 0.1"):
        workbench.rms_tracking_error(fam, [40.0], rtol=0.5)
    with pytest.raises(GridSizeError, match=r"max_doublings = 40 .*exceeds the limit of 5,000,000"):
        workbench.rms_tracking_error(fam, [40.0], max_doublings=40)


# -- ε sweeps add to the family's gains --------------------------------------------------
def test_eps_sweep_keeps_the_familys_other_gains(baseline):
    """RC-LMO with D7 = 3e6 N: with ε1 = 1 added it is unstable at 10 m/s (the plant's
    own poles with both gain sets, typed here).  Sweeping ε1 over that family must see
    the instability (the bug replaced D7 by the steering gains and reported stable)."""
    fam = dict(params=baseline, gains={"D7": 3e6})
    g = {**controllers_steering(baseline, (1.0, 0.0, 0.0)), "D7": 3e6}
    direct = plants.build(baseline, speed=10.0, gains=g).poles().real.max()
    assert direct > 0.1
    smap = workbench.stability_map(fam, "eps1", [0.0, 1.0], [10.0, 20.0])
    assert smap.abscissa[1, 0] == pytest.approx(direct, rel=1e-9) and not smap.stable[1, 0]
    rl = workbench.root_locus(fam, "eps1", [0.0, 1.0], speed=10.0)
    want = np.sort_complex(plants.build(baseline, speed=10.0, gains=g).poles())
    np.testing.assert_allclose(np.sort_complex(rl.poles[-1]), want, rtol=1e-9)
    # a family's eps and gains add up the same way
    both = workbench.spectral_abscissa(dict(fam, eps=(1.0, 0.0, 0.0)), [10.0])[0]
    assert both == pytest.approx(direct, rel=1e-9)


# -- caps ----------------------------------------------------------------------------------
def test_caps_say_the_size_the_limit_and_how_to_raise_it(fam, monkeypatch):
    with pytest.raises(GridSizeError, match=re.escape(
            "critical_speeds: speed_range 1–1e+07 m/s at grid_step 0.25 m/s: 39,999,997 points exceeds "
            "the limit of 200,000 ('speed_grid'); use a coarser grid, or raise the limit with "
            "RAILWB_LIMIT_SPEED_GRID=N (environment) or plants.validation.LIMITS['speed_grid'] = N")):
        workbench.critical_speeds(fam, (1.0, 1e7))
    monkeypatch.setitem(validation.LIMITS, "response_points", 1000)
    with pytest.raises(GridSizeError, match=r"acceleration_psd: 2,000 frequencies × 1 speeds: 2,000 points"):
        workbench.acceleration_psd(fam, np.logspace(-1, 2, 2000), [40.0])
    monkeypatch.setitem(validation.LIMITS, "map_points", 100)
    with pytest.raises(GridSizeError, match=r"stability_map: 11 values × 11 speeds: 121 points"):
        workbench.stability_map(fam, "K_b", np.linspace(1e6, 2e6, 11), np.linspace(10, 20, 11))
    monkeypatch.setitem(validation.LIMITS, "parameter_values", 10)
    with pytest.raises(GridSizeError, match=r"values of 'K_b': 11 points exceeds the limit of 10"):
        workbench.root_locus(fam, "K_b", np.linspace(1e6, 2e6, 11), speed=40.0)
    # the environment variable raises (or lowers) a cap
    monkeypatch.setenv("RAILWB_LIMIT_MAP_POINTS", "1000")
    assert workbench.stability_map(fam, "K_b", np.linspace(1e6, 2e6, 10), np.linspace(10, 20, 11)).stable.shape == (10, 11)
    monkeypatch.setenv("RAILWB_LIMIT_MAP_POINTS", "lots")
    with pytest.raises(GridSizeError, match=r"RAILWB_LIMIT_MAP_POINTS='lots': expected a positive whole number"):
        workbench.stability_map(fam, "K_b", [1e6, 2e6], [10.0, 20.0])


def test_response_chunks_do_not_change_the_numbers(fam, monkeypatch):
    """The frequency response is solved in chunks to bound memory; chunking only splits
    the batch, so the ASD is identical (to the last bits of the batched solve)."""
    from workbench.analysis import response
    whole = workbench.acceleration_psd(fam, F, [40.0, 80.0]).psd
    monkeypatch.setattr(response, "CHUNK_POINTS", 7)
    np.testing.assert_allclose(workbench.acceleration_psd(fam, F, [40.0, 80.0]).psd, whole, rtol=1e-13)


def test_score_respects_the_work_size_caps(baseline, monkeypatch):
    """score's per-speed frequency responses count against 'response_points' and its
    stability scan against 'speed_grid', like every other analysis."""
    import workbench
    fam = dict(params=baseline, carbody="lmo")
    monkeypatch.setitem(validation.LIMITS, "response_points", 2000)
    with pytest.raises(GridSizeError, match=r"score: 2 speeds × 1,500 frequencies: 3,000 points exceeds the limit"):
        workbench.score(fam, speeds=["100 mph", "150 mph"], margins=False)
    monkeypatch.setitem(validation.LIMITS, "response_points", 10**6)
    monkeypatch.setitem(validation.LIMITS, "speed_grid", 100)
    with pytest.raises(GridSizeError, match=r"score: stability scan of n_grid = 600 speeds: 600 points"):
        workbench.score(fam, speeds=["100 mph"], margins=False)
