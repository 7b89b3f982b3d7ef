"""IEC 61400-1 ed. 4 load cases (loads.iec): the deterministic events against the standard's
formulas evaluated by hand, the wind field they drive, the DLC table's expansion into cases and
``flexrotor dlc``."""
import numpy as np
import pytest
import yaml
from conftest import cli_error

from loads.build import wind_field
from loads.cases import load_cases
from loads.cli import main
from loads.config import RunConfig
from loads.iec import DLC_SAFETY, gust_series
from turbines import DefinitionError

D, HUB = 164.0, 120.0
# class IB at 10 m/s: sigma_1 = 0.14 (0.75 x 10 + 5.6), Lambda_1 = 42 m
S1, LAM = 0.14 * 13.1, 42.0


def _at(g, key, t):
    return float(np.interp(t, g["time_s"], g[key]))


def test_extreme_operating_gust_by_hand():
    g = gust_series("EOG", 1, 10.0, "IB", D, HUB, start=20.0, duration=60.0)
    v_gust = min(1.35 * (0.8 * 1.4 * 50.0 - 10.0), 3.3 * S1 / (1 + 0.1 * D / LAM))
    assert v_gust == pytest.approx(4.3525, abs=1e-3)
    # the peak at T/2 = 5.25 s: sin(3 pi/2)(1 - cos(pi)) = -2
    assert _at(g, "speed_m_s", 25.25) == pytest.approx(10.0 + 0.74 * v_gust, rel=1e-6)
    # the dip at T/4: sin(3 pi/4)(1 - cos(pi/2))
    assert _at(g, "speed_m_s", 20.0 + 10.5 / 4) == pytest.approx(
        10.0 - 0.37 * v_gust * np.sin(0.75 * np.pi), rel=1e-4)
    assert _at(g, "speed_m_s", 10.0) == 10.0 and _at(g, "speed_m_s", 40.0) == 10.0


def test_coherent_gust_direction_change_and_shear_by_hand():
    ecd = gust_series("ECD", -1, 10.0, "IB", D, HUB, 10.0, 40.0)
    assert _at(ecd, "speed_m_s", 15.0) == pytest.approx(10.0 + 7.5)        # half the 15 m/s
    assert _at(ecd, "speed_m_s", 30.0) == pytest.approx(25.0)
    assert _at(ecd, "direction_deg", 30.0) == pytest.approx(-72.0)         # 720 / V_hub
    edc = gust_series("EDC", 1, 10.0, "IB", D, HUB, 10.0, 40.0)
    theta = np.degrees(4 * np.arctan(S1 / (10.0 * (1 + 0.1 * D / LAM))))
    assert _at(edc, "direction_deg", 30.0) == pytest.approx(theta)
    assert _at(edc, "direction_deg", 13.0) == pytest.approx(theta / 2)
    ews = gust_series("EWS-V", 1, 10.0, "IB", D, HUB, 10.0, 40.0)
    amp = 2.5 + 0.2 * 6.4 * S1 * (D / LAM) ** 0.25
    assert _at(ews, "vertical_shear_m_s", 16.0) == pytest.approx(2 * amp, rel=1e-9)
    assert _at(ews, "vertical_shear_m_s", 25.0) == 0.0                     # over after 12 s
    assert np.all(ews["horizontal_shear_m_s"] == 0.0)


def test_the_wind_field_carries_the_event():
    cfg = RunConfig.from_dict({"wind": {"kind": "gust", "gust": "EWS-V", "speed_m_s": 10.0,
                                        "gust_start_s": 5.0}, "duration_s": 30.0})
    w = wind_field(cfg, HUB, D)
    amp = 2.5 + 0.2 * 6.4 * S1 * (D / LAM) ** 0.25
    top, bottom = np.array([0.0, 0.0, HUB + D / 2]), np.array([0.0, 0.0, HUB - D / 2])
    du = w.velocity(top, 11.0)[0] - w.velocity(bottom, 11.0)[0]
    assert du == pytest.approx(2 * amp, rel=1e-9)          # the shear across the diameter
    cfg = RunConfig.from_dict({"wind": {"kind": "gust", "gust": "ECD", "speed_m_s": 10.0,
                                        "gust_start_s": 5.0}, "duration_s": 30.0})
    w = wind_field(cfg, HUB, D)
    u = w.velocity(np.array([0.0, 0.0, HUB]), 25.0)
    assert np.degrees(np.arctan2(u[1], u[0])) == pytest.approx(72.0)
    assert np.hypot(u[0], u[1]) == pytest.approx(25.0)


def test_unknown_gust_and_sign_are_one_error():
    with pytest.raises(DefinitionError) as exc:
        RunConfig.from_dict({"wind": {"kind": "gust", "gust": "EXG"}})
    assert exc.value.field == "wind.gust"
    with pytest.raises(DefinitionError) as exc:
        RunConfig.from_dict({"wind": {"kind": "gust", "gust_sign": 0}})
    assert exc.value.field == "wind.gust_sign"


def test_a_dlc_section_expands_into_named_cases(tmp_path):
    (tmp_path / "m.yaml").write_text(yaml.safe_dump({
        "name": "iwt", "turbine": "iwt-7.5-164", "structure": {"blade": {"model": "rigid"}},
        "dlc": {"class": "IIA", "cases": ["1.2", "1.4", "6.1"], "wind": [6, 12],
                "seeds": 2, "duration_s": 120, "yaw_deg": [-8, 0]}}))
    cases = {c.name: c for c in load_cases(tmp_path / "m.yaml")}
    # 1.2: 2 winds x 2 yaws x 2 seeds; 1.4: V_r - 2, V_r, V_r + 2 x 2 signs; 6.1: 2 yaws x 2
    assert len(cases) == 8 + 6 + 4
    c = cases["dlc12_wsp06_wdir352_s1002"]
    assert (c.dlc, c.seed, c.wind.direction_deg, c.wind.turbulence_class) == ("1.2", 1002,
                                                                           -8.0, "IIA")
    assert c.drive.controller == "baseline" and c.duration_s == 150.0
    assert c.outputs.stats_from_s == 30.0 and c.wind.shear_exponent == 0.2
    assert c.structure.blade.model == "rigid"              # the base case's settings stay
    g = cases["dlc14_wsp11p7_ecdm"]
    assert (g.wind.kind, g.wind.gust, g.wind.gust_sign) == ("gust", "ECD", -1)
    p = cases["dlc61_wsp42p5_wdir008_s1001"]                  # class II: V_ref 42.5 m/s
    assert p.wind.turbulence_model == "EWM" and p.drive.pitch_deg == 90.0
    assert p.drive.controller is None and p.drive.speed_rpm == 0.0
    assert DLC_SAFETY["6.2"] == 1.1 and DLC_SAFETY["1.3"] == 1.35


@pytest.mark.parametrize("spec, field", [
    ({"cases": ["9.9"]}, "dlc.cases"), ({"cases": []}, "dlc.cases"),
    ({"cases": ["1.2"], "class": "IVA"}, "dlc.class"),
    ({"cases": ["1.2"], "seed": 3}, "dlc.seed"),
])
def test_bad_dlc_sections_name_the_key(tmp_path, spec, field):
    (tmp_path / "m.yaml").write_text(yaml.safe_dump({"turbine": "iwt-7.5-164", "dlc": spec}))
    with pytest.raises(DefinitionError) as exc:
        load_cases(tmp_path / "m.yaml")
    assert exc.value.field == field


def test_flexrotor_dlc_writes_a_matrix_that_batch_reads(tmp_path, capsys):
    out = tmp_path / "matrix.yaml"
    assert main(["dlc", "iwt-7.5-164", "--class", "IB", "--dlc", "1.2", "--wind", "4:24:2",
                 "--seeds", "6", "--duration", "600", "--out", str(out), "--quiet"]) == 0
    cases = load_cases(out)
    assert len(cases) == 11 * 6
    names = {c.name for c in cases}
    assert "dlc12_wsp04_wdir000_s1001" in names and "dlc12_wsp24_wdir000_s1006" in names
    assert {c.duration_s for c in cases} == {630.0}
    assert "66 cases" in capsys.readouterr().out


@pytest.mark.parametrize("argv, option", [
    (["--dlc", "3.1"], "--dlc"), (["--wind", "30:40:2"], "--wind"),
    (["--seeds", "0"], "--seeds"), (["--class", "IZ"], "--class"),
])
def test_flexrotor_dlc_bad_options_exit_2(tmp_path, capsys, argv, option):
    base = ["dlc", "iwt-7.5-164", "--dlc", "1.2", "--out", str(tmp_path / "m.yaml")]
    opts = dict(zip(base[2::2], base[3::2]))
    opts.update(dict(zip(argv[::2], argv[1::2])))
    args = ["dlc", "iwt-7.5-164", *[x for kv in opts.items() for x in kv]]
    code, err = cli_error(args, capsys)
    assert code == 2
    assert len(err) == 1 and option in err[0]
