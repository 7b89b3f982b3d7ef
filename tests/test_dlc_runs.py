"""Closed-loop turbulent load cases in the time domain (slow): the baseline controller on the
IWT-7.5-164 in DLC 1.2 below and above rated against the steady operating curve, an idling
rotor in the 50-year storm of DLC 6.1, and ROSCO's DISCON library holding the NREL 5 MW at
rated speed. The whole DLC 1.2 series is in docs/load-cases.md."""
import importlib.util
import subprocess
import sys

import numpy as np
import pytest
from conftest import REPO

from aero.operating import operating_curve
from loads.build import simulate, turbulent_field
from loads.cases import config_from_dict, expand_all
from loads.cli import main
from loads.config import ControllerConfig
from loads.controller import cached_tuning
from turbines import load_turbine

pytestmark = pytest.mark.slow
IWT = "iwt-7.5-164"
WINDOW = 300.0


def _dlc(case: str, wind: float, seed: int = 1001, duration: float = WINDOW, **base):
    data = {"turbine": {"name": IWT}, **base,
            "dlc": {"class": "IB", "cases": [case], "wind": [wind], "seeds": 1,
                    "seed0": seed, "duration_s": duration}}
    cases = [config_from_dict(d, "test") for d in expand_all(data, "test")]
    return cases[0]


def _window(df, cfg):
    return df[df["time"] >= cfg.outputs.stats_from_s]


def _disc_wind(cfg, defn, t0: float, t1: float) -> np.ndarray:
    """The rotor-disc average of the longitudinal wind of the case's field, per time sample
    in [t0, t1) [s]."""
    f = turbulent_field(cfg, defn.layout.hub_height_m, defn.rotor_diameter_m)
    Y, Z = np.meshgrid(f.y, f.z - defn.layout.hub_height_m, indexing="ij")
    disc = Y**2 + Z**2 <= (defn.rotor_diameter_m / 2) ** 2
    t = np.arange(f.velocity.shape[0]) * f.dt
    sel = (t >= t0) & (t < t1)
    return f.velocity[sel][:, disc, 0].mean(axis=1)


def test_dlc12_below_rated_on_the_steady_curve():
    """8 m/s, 600 s: the mean electrical power within 3 % of the steady curve at the mean
    wind, and within 3 % of the quasi-steady expectation (the steady curve's power averaged
    over the rotor-disc wind series, which carries turbulence's cubic gain); the torque law
    keeps the rotor in regions 2 and 2.5."""
    cfg = _dlc("1.2", 8.0, duration=600.0)
    df = simulate(cfg)
    assert df.attrs["status"] == "completed"
    d = _window(df, cfg)
    defn = load_turbine(IWT)
    points, _ = operating_curve(defn, np.arange(3.0, 12.01, 0.25))
    v = np.array([p["wind_speed_m_s"] for p in points])
    P = np.array([p["electrical_power_W"] for p in points])
    mean = d["electricalPower"].mean()
    assert mean == pytest.approx(np.interp(8.0, v, P), rel=0.03)
    disc = _disc_wind(cfg, defn, cfg.outputs.stats_from_s, cfg.duration_s)
    assert mean == pytest.approx(np.interp(disc, v, P).mean(), rel=0.03)
    assert d["controlRegion"].isin([2.0, 2.5]).mean() > 0.95


def test_dlc12_above_rated_holds_rated_power():
    """18 m/s: the mean electrical power within 1 % of rated, the pitch working, the speed
    within +-10 % of rated."""
    cfg = _dlc("1.2", 18.0)
    df = simulate(cfg)
    assert df.attrs["status"] == "completed"
    d = _window(df, cfg)
    op = load_turbine(IWT).operation
    w_rated = op.rated_rotor_speed_rpm * np.pi / 30
    assert d["electricalPower"].mean() == pytest.approx(op.rated_power_w, rel=0.01)
    assert np.degrees(d["pitch_1"].std()) > 0.5                       # the pitch works
    tu = cached_tuning(IWT, None, ControllerConfig())
    assert np.degrees(d["pitch_1"].min()) >= tu.fine_pitch_deg - 0.5
    assert d["rotorSpeed"].max() < 1.1 * w_rated
    assert d["rotorSpeed"].min() > 0.9 * w_rated


def test_dlc61_idling_rotor_does_not_run_away():
    cfg = _dlc("6.1", 50.0, duration=120.0)
    df = simulate(cfg)
    assert df.attrs["status"] == "completed"
    d = _window(df, cfg)
    assert d["hubWindSpeed"].mean() == pytest.approx(50.0, rel=0.05)
    assert np.degrees(d["pitch_1"]).min() == pytest.approx(90.0, abs=1e-6)
    # feathered and without generator torque the rotor idles (600 s here: mean 6-7 %, peaks
    # 14-15 % of rated speed, docs/load-cases.md): a run-away would head for rated speed
    rated = load_turbine(IWT).operation.rated_rotor_speed_rpm * np.pi / 30
    assert d["rotorSpeed"].abs().max() < 0.2 * rated
    assert d["rotorSpeed"].mean() < 0.1 * rated


def _rosco_library(tmp_path_factory):
    """ROSCO's libdiscon from the ``rosco`` wheel: installed, or installed here without its
    dependencies into a scratch folder (the wheel exists for some Python versions only)."""
    from loads.discon import rosco_library
    lib = rosco_library()
    if lib is not None:
        return lib
    target = tmp_path_factory.mktemp("rosco")
    r = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps",
                        "--target", str(target), "rosco==2.10.6"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip("the rosco wheel is not installable here (Python "
                    f"{sys.version_info.major}.{sys.version_info.minor}): "
                    + (r.stderr.strip().splitlines() or ["pip failed"])[-1])
    sys.path.insert(0, str(target))
    importlib.invalidate_caches()
    lib = rosco_library()
    if lib is None:
        pytest.skip("the rosco wheel installed without a libdiscon")
    return lib


def test_rosco_holds_rated_speed_in_turbulent_wind(tmp_path_factory, capfd):
    lib = _rosco_library(tmp_path_factory)
    out = tmp_path_factory.mktemp("nrel5mw")
    deck = REPO / "tests" / "data" / "nrel5mw-openfast"
    assert main(["import", "openfast", str(deck / "Main_Onshore.fst"), "--out", str(out),
                 "--name", "nrel-5mw", "--discon", str(deck / "5MW_Baseline" / "DISCON.IN"),
                 "--quiet"]) == 0
    cfg = _dlc("1.2", 18.0, duration=150.0, turbine={"name": str(out)},
               structure={"blade": {"model": "rigid"}, "tower": {"model": "rigid"}},
               drive={"control": {"library": str(lib), "parameter_file": str(
                   REPO / "tests" / "data" / "rosco" / "DISCON_NREL5MW.IN")}})
    cfg = cfg.replace(drive=cfg.drive.replace(controller="discon"))
    df = simulate(cfg)
    capfd.readouterr()                                 # ROSCO's banner on stdout
    assert df.attrs["status"] == "completed"
    d = _window(df, cfg)
    rated = load_turbine(out).operation.rated_rotor_speed_rpm * np.pi / 30
    assert d["rotorSpeed"].max() < 1.1 * rated and d["rotorSpeed"].min() > 0.9 * rated
    assert d["rotorSpeed"].mean() == pytest.approx(rated, rel=0.02)
    assert np.degrees(d["pitch_1"].std()) > 0.5                           # ROSCO pitches
    assert d["electricalPower"].mean() == pytest.approx(5e6, rel=0.03)
