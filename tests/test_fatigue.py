"""Fatigue and extreme loads (loads.fatigue, loads.postprocess, flexrotor post): DELs of
series whose cycles are known, against pCrunch on the same series, the Rayleigh lifetime
weighting by hand, the extreme table's safety factors, the OpenFAST names, and the CLI."""
import json

import numpy as np
import pandas as pd
import pytest
from conftest import cli_error

from loads.cli import main
from loads.config import RunConfig
from loads.fatigue import (
    damage_equivalent_load,
    lifetime_del,
    rainflow,
    rayleigh_bin_probabilities,
    wohler_exponent,
)
from loads.openfast_names import to_openfast
from loads.postprocess import post_results
from loads.runner import CHANNELS_FILE, SUMMARY_FILE, write_channels


def test_del_of_a_sine_is_its_range_scaled_by_the_cycle_count():
    """n cycles of range 2A in T seconds: DEL = 2A (n / (f_eq T))^(1/m)."""
    T, f, A, m = 100.0, 0.35, 3.0, 4.0
    t = np.arange(0.0, T, 0.01)
    x = 7.0 + A * np.sin(2 * np.pi * f * t)
    ranges, means = rainflow(x)
    assert len(ranges) == pytest.approx(f * T, abs=1)
    np.testing.assert_allclose(np.sort(ranges)[2:], 2 * A, rtol=2e-3)   # levels of k = 256
    np.testing.assert_allclose(means[ranges > A], 7.0, atol=0.05)
    expected = 2 * A * (len(ranges) / T) ** (1 / m)
    assert damage_equivalent_load(x, m, T) == pytest.approx(expected, rel=5e-3)
    # two frequencies superposed: the small cycles ride on the large ones
    y = A * np.sin(2 * np.pi * 0.1 * t) + 0.2 * A * np.sin(2 * np.pi * 2.0 * t)
    assert damage_equivalent_load(y, 10.0, T) > damage_equivalent_load(
        A * np.sin(2 * np.pi * 0.1 * t), 10.0, T)


pcrunch = pytest.importorskip("pCrunch", reason="pCrunch (test extra) not installed")


@pytest.mark.parametrize("m", [4.0, 10.0])
def test_del_equals_pcrunch_on_the_same_series(m):
    from pCrunch import FatigueParams
    rng = np.random.default_rng(7)
    T, dt = 600.0, 0.05
    t = np.arange(0.0, T + dt / 2, dt)
    # a narrow-band load: 1P-like sine plus filtered noise
    noise = np.convolve(rng.normal(size=len(t)), np.ones(40) / 40, "same")
    x = 2e7 + 5e6 * np.sin(2 * np.pi * 0.16 * t) + 3e6 * noise
    theirs = FatigueParams(slope=m).compute_del(x, t[-1] - t[0])
    assert damage_equivalent_load(x, m, t[-1] - t[0]) == pytest.approx(theirs, rel=0.01)


def test_rayleigh_bins_by_hand():
    v_ave = 10.0
    F = lambda v: 1 - np.exp(-np.pi * (v / (2 * v_ave)) ** 2)   # noqa: E731
    p = rayleigh_bin_probabilities([4.0, 6.0, 8.0], v_ave)
    np.testing.assert_allclose(p, [F(5) - F(3), F(7) - F(5), F(9) - F(7)], rtol=1e-12)
    # lifetime DEL of two bins with constant damage rates r_b: (sum p_b r_b)^(1/m)
    rates = pd.DataFrame({"wind_m_s": [8.0, 8.0, 12.0], "rate": [1.0e3, 3.0e3, 5.0e3]})
    p = rayleigh_bin_probabilities([8.0, 12.0], v_ave)
    assert lifetime_del(rates, v_ave, 4.0) == pytest.approx(
        (p[0] * 2.0e3 + p[1] * 5.0e3) ** 0.25, rel=1e-12)


def test_weibull_bins_and_a_site_distribution():
    from loads.fatigue import weibull_bin_probabilities
    F = lambda v: 1 - np.exp(-(v / 9.0) ** 2.4)   # noqa: E731
    np.testing.assert_allclose(weibull_bin_probabilities([6.0, 10.0], 2.4, 9.0),
                               [F(8) - F(4), F(12) - F(8)], rtol=1e-12)
    rates = pd.DataFrame({"wind_m_s": [6.0, 10.0], "rate": [1.0, 4.0]})
    p = weibull_bin_probabilities([6.0, 10.0], 2.4, 9.0)
    assert lifetime_del(rates, 10.0, 4.0, weibull=(2.4, 9.0)) == pytest.approx(
        (p[0] + 4 * p[1]) ** 0.25, rel=1e-12)


def test_wohler_exponents_by_channel():
    assert wohler_exponent("bladeRootBending_Mx_1") == 10.0
    assert wohler_exponent("towerBottom_bendingMoment_My") == 4.0
    assert wohler_exponent("rotorSpeed") is None
    assert wohler_exponent("bladeRootBending_Mx_1", {"bladeRoot*": 12}) == 12.0


def _fake_case(folder, name, dlc, wind, amp, f, T=200.0, status="completed"):
    """A case folder as flexrotor run writes it: a sine root moment of amplitude ``amp``."""
    t = np.arange(0.0, T + 1e-9, 0.05)
    df = pd.DataFrame({"time": t, "rotorSpeed": 1.0 + 0 * t,
                       "bladeRootBending_Mx_1": 1e7 + amp * np.sin(2 * np.pi * f * t),
                       "pitch_1": 0.1 + 0 * t})
    df.attrs["units"] = {"time": "s", "rotorSpeed": "rad/s", "bladeRootBending_Mx_1": "N m",
                         "pitch_1": "rad"}
    df.attrs["status"] = status
    cfg = RunConfig.from_dict({"name": name, "dlc": dlc, "seed": 1,
                               "wind": {"kind": "turbulent", "speed_m_s": wind,
                                        "turbulence_class": "IB"}})
    out = folder / name
    out.mkdir(parents=True)
    write_channels(df, out / CHANNELS_FILE, {"case": name}, "float64")
    (out / SUMMARY_FILE).write_text(json.dumps({
        "case": cfg.as_dict(), "status": status,
        "statistics_window": {"start_s": 20.0, "end_s": T}}))


@pytest.fixture
def results(tmp_path):
    _fake_case(tmp_path, "dlc12_wsp08_wdir000_s1", "1.2", 8.0, 2e6, 0.2)
    _fake_case(tmp_path, "dlc12_wsp08_wdir000_s2", "1.2", 8.0, 3e6, 0.2)
    _fake_case(tmp_path, "dlc12_wsp16_wdir000_s1", "1.2", 16.0, 5e6, 0.2)
    _fake_case(tmp_path, "dlc13_wsp16_wdir000_s1", "1.3", 16.0, 8e6, 0.2)
    _fake_case(tmp_path, "dlc13_wsp16_wdir000_s9", "1.3", 16.0, 9e6, 0.2, status="diverged")
    return tmp_path


def test_post_statistics_lifetime_and_extremes(results):
    res = post_results(results)
    st = res.statistics.set_index(["case", "channel"])
    row = st.loc[("dlc12_wsp16_wdir000_s1", "bladeRootBending_Mx_1")]
    assert row["max"] == pytest.approx(1e7 + 5e6, rel=1e-6)        # over the window only
    assert row["duration_s"] == pytest.approx(180.0)
    # each case's DEL: 36 cycles of range 2 amp in 180 s
    n = 0.2 * 180.0
    assert row["del_"] == pytest.approx(2 * 5e6 * (n / 180.0) ** 0.1, rel=5e-3)
    assert "dlc13_wsp16_wdir000_s9" in res.skipped
    # lifetime: bins 8 (two seeds averaged) and 16 m/s, Rayleigh with V_ave = 0.2 x 50
    life = res.lifetime.set_index("channel").loc["bladeRootBending_Mx_1", "lifetime_del"]
    p = rayleigh_bin_probabilities([8.0, 16.0], 10.0)
    r8 = 0.5 * ((2 * 2e6) ** 10 + (2 * 3e6) ** 10) * 0.2
    r16 = (2 * 5e6) ** 10 * 0.2
    assert life == pytest.approx((p[0] * r8 + p[1] * r16) ** 0.1, rel=2e-2)
    ex = res.extremes.set_index(["dlc", "channel"]).loc[("1.3", "bladeRootBending_Mx_1")]
    assert ex["safety_factor"] == 1.35
    assert ex["design_max"] == pytest.approx(1.35 * (1e7 + 8e6), rel=1e-6)
    assert ex["max_case"] == "dlc13_wsp16_wdir000_s1"
    assert res.extremes.set_index(["dlc", "channel"]).loc[
        ("1.2", "bladeRootBending_Mx_1"), "safety_factor"] == 1.0


def test_flexrotor_post_json_and_files(results, capsys):
    assert main(["post", str(results), "--del", "--extremes", "--json"]) == 0
    out = capsys.readouterr()
    data = json.loads(out.out)
    case = data["cases"]["dlc12_wsp08_wdir000_s2"]["bladeRootBending_Mx_1"]
    assert set(case) == {"mean", "std", "min", "max", "del"}
    assert "bladeRootBending_Mx_1" in data["lifetime_del"]
    assert any(r["dlc"] == "1.3" for r in data["extremes"])
    assert "left out" in out.err
    st = pd.read_parquet(results / "post" / "statistics.parquet")
    assert {"case", "channel", "mean", "std", "min", "max", "del"} <= set(st.columns)
    assert (results / "post" / "extremes.csv").is_file()


def test_flexrotor_post_openfast_names(results, capsys):
    assert main(["post", str(results), "--json", "--openfast-names"]) == 0
    data = json.loads(capsys.readouterr().out)
    case = data["cases"]["dlc12_wsp16_wdir000_s1"]
    assert case["RotSpeed"]["mean"] == pytest.approx(30 / np.pi)           # rpm
    assert case["RootMxb1"]["max"] == pytest.approx((1e7 + 5e6) * 1e-3, rel=1e-6)   # kN m


@pytest.mark.parametrize("argv, option", [
    (["post", "/nonexistent/folder"], "/nonexistent/folder"),
    (["post", ".", "--feq", "0"], "--feq"),
    (["post", ".", "--wohler", "bladeRoot*=x"], "--wohler"),
    (["post", ".", "--weibull", "2"], "--weibull"),
])
def test_flexrotor_post_bad_input_is_one_line(capsys, argv, option):
    code, err = cli_error(argv, capsys)
    assert code == 2
    assert len(err) == 1 and option in err[0]


def test_openfast_coned_root_moments_turn_with_pitch():
    p = np.radians(30.0)
    df = pd.DataFrame({"pitch_1": [p], "bladeRootBending_Mx_1": [2e6],
                       "bladeRootBending_My_1": [1e6]})
    of = to_openfast(df, blades=1)
    mx_b, my_b = 2e3, 1e3           # kN m: in-plane Mx and out-of-plane My keep their names
    assert (of["RootMxb1"][0], of["RootMyb1"][0]) == pytest.approx((mx_b, my_b))
    assert of["RootMxc1"][0] == pytest.approx(np.cos(p) * mx_b + np.sin(p) * my_b)
    assert of["RootMyc1"][0] == pytest.approx(-np.sin(p) * mx_b + np.cos(p) * my_b)
    assert np.hypot(of["RootMxc1"][0], of["RootMyc1"][0]) == pytest.approx(np.hypot(mx_b, my_b))
    assert of.attrs["units"]["BldPitch1"] == "deg" and of["BldPitch1"][0] == pytest.approx(30)
