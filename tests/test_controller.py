"""The closed-loop controllers (loads.controller, loads.discon): the baseline's torque law and
pitch actuator against their formulas, its tuning against the closed-loop dynamics it was
designed for, region-2 tracking against the optimal tip-speed ratio, the DISCON interface
against a controller library compiled here from C, and the configuration rules."""
import ctypes
import itertools
import shutil
import subprocess

import numpy as np
import pytest
from conftest import REPO
from scipy.integrate import solve_ivp

from loads.build import simulate
from loads.config import ControllerConfig, RunConfig
from loads.controller import BaselineController, PitchActuator, _cache_file, cached_tuning
from turbines import DefinitionError, load_turbine

IWT = "iwt-7.5-164"


@pytest.fixture(scope="module")
def tuning():
    return cached_tuning(IWT, None, ControllerConfig())


def _case(wind: dict, duration: float, control: dict | None = None, **extra) -> RunConfig:
    return RunConfig.from_dict({
        "turbine": {"name": IWT},
        "structure": {"blade": {"model": "rigid"}, "tower": {"model": "rigid"}},
        "drive": {"mode": "free", "controller": "baseline", "control": control or {},
                  **extra.pop("drive", {})},
        "wind": wind, "aero": {"model": "bem", **extra.pop("aero", {})},
        "duration_s": duration, "outputs": {"dt_s": 0.04}, **extra})


def test_torque_law_regions_and_limits(tuning):
    c = BaselineController(tuning, ControllerConfig(), tuning.omega_rated, tuning.fine_pitch_deg)
    tu, k = tuning, tuning.k_opt
    # region 2: the optimal-tip-speed-ratio law
    w2 = 0.8 * tu.omega_rated
    assert c.torque_law(w2, tu.fine_pitch_deg) == pytest.approx(k * w2**2, rel=1e-12)
    assert c.region == 2.0
    # region 1.5: linear from zero at the minimum speed to k w^2 at 1.1 x minimum
    w15 = 1.1 * tu.omega_min
    assert c.torque_law(tu.omega_min, 0.0) == 0.0
    assert c.torque_law(0.5 * (tu.omega_min + w15), tu.fine_pitch_deg) == pytest.approx(
        0.5 * k * w15**2, rel=1e-9)
    # region 2.5 reaches rated torque at 99 % rated speed
    assert c.torque_law(0.99 * tu.omega_rated - 1e-12, tu.fine_pitch_deg) == pytest.approx(
        tu.rated_torque, rel=1e-9)
    # region 3, constant torque (the default): rated torque at any speed
    for w in (0.9 * tu.omega_rated, tu.omega_rated, 1.1 * tu.omega_rated):
        assert c.torque_law(w, tu.fine_pitch_deg + 5) == tu.rated_torque
    # constant power: efficiency x torque x speed = rated power
    cp = BaselineController(tuning, ControllerConfig(above_rated="power"), tu.omega_rated,
                            tu.fine_pitch_deg)
    for w in (tu.omega_rated, 1.1 * tu.omega_rated):
        assert tu.efficiency * cp.torque_law(w, tu.fine_pitch_deg + 5) * w == pytest.approx(
            tu.rated_power_w, rel=1e-12)
    # rated torque from the definition: P / (eta omega)
    op = load_turbine(IWT).operation
    assert tu.rated_torque == pytest.approx(op.rated_power_w / (op.efficiency
                                                                * op.rated_rotor_speed_rpm
                                                                * np.pi / 30))


def test_pitch_actuator_is_the_second_order_ode_solution():
    w, z = 2 * np.pi * 1.0, 0.7
    act = PitchActuator(2.0, w, z)
    commands = [(0.0, 5.0), (0.3, 4.0), (0.65, 8.0), (1.0, 8.0)]
    for t, c in commands:
        act.command(t, c)
        if t == 0.65:
            t_read = np.linspace(0.65, 1.0, 8)
            got = [act(x) for x in t_read]
    # the same commands integrated numerically
    y = np.array([2.0, 0.0])
    for (t0, c), (t1, _) in itertools.pairwise(commands):
        sol = solve_ivp(lambda t, s, c=c: [s[1], -2 * z * w * s[1] - w * w * (s[0] - c)],
                        (t0, t1), y, rtol=1e-11, atol=1e-12, dense_output=True)
        if t0 == 0.65:
            ref = sol.sol(t_read)[0]
        y = sol.y[:, -1]
    np.testing.assert_allclose(got, ref, atol=1e-8)


def test_gains_give_the_designed_closed_loop(tuning):
    """Above rated, a small wind step: the speed error of a rigid rotor with quasi-steady
    inflow, a fast filter and actuator is the designed second-order response
    A exp(-zeta w_n t) sin(w_d t): w_n and zeta fitted to it within 10 %."""
    from scipy.optimize import curve_fit
    control = {"speed_filter_hz": 20.0, "actuator_frequency_hz": 10.0, "max_pitch_rate_deg_s": 50,
               "pitch_frequency_rad_s": 0.6, "pitch_damping": 0.7}
    df = simulate(_case({"kind": "step", "speed_m_s": 16.0, "step_time_s": 10.0,
                         "step_to_m_s": 16.3}, 40.0, control, aero={"inflow": "quasi-steady"},
                        time_step_s=0.02))
    assert df.attrs["status"] == "completed"
    t = df["time"].to_numpy() - 10.0
    e = df["rotorSpeed"].to_numpy() - tuning.omega_rated
    sel = t > 0.0
    e0 = e[(t > -2) & (t < 0)].mean()

    def model(t, a, wn, zeta):
        wd = wn * np.sqrt(max(1 - zeta**2, 1e-6))
        return e0 + a * np.exp(-zeta * wn * t) * np.sin(wd * t)
    (_a, wn, zeta), _ = curve_fit(model, t[sel], e[sel], p0=[e[sel].max(), 0.6, 0.7])
    assert wn == pytest.approx(0.6, rel=0.10)
    assert zeta == pytest.approx(0.7, rel=0.10)
    assert np.abs(e[t > 25]).max() < 0.1 * np.abs(e[sel]).max()      # back on rated speed


def test_region_2_settles_on_the_optimal_tip_speed_ratio(tuning):
    """Started 10 % slow at 8 m/s, the rotor accelerates until the k omega^2 torque balances
    the aerodynamic torque: the steady curve's speed (optimal tip-speed ratio) and power."""
    w8, _ = tuning.initial(8.0)
    df = simulate(_case({"speed_m_s": 8.0}, 90.0, aero={"inflow": "quasi-steady"},
                        drive={"omega_rad_s": 0.9 * w8}))
    end = df[df["time"] > 80]
    assert end["rotorSpeed"].mean() == pytest.approx(w8, rel=0.005)
    assert end["pitch_1"].max() == pytest.approx(np.radians(tuning.fine_pitch_deg), abs=1e-6)
    assert (end["controlRegion"] == 2.0).all()


def test_tuning_cache_round_trips_and_follows_the_files(tmp_path, monkeypatch, tuning):
    monkeypatch.setenv("FLEXROTOR_CACHE", str(tmp_path / "cache"))
    folder = tmp_path / "iwt"
    shutil.copytree(REPO / "turbines" / "data" / "iwt-7.5-164", folder)
    a = _cache_file(str(folder), None, ControllerConfig())
    a.parent.mkdir(parents=True)
    # a cache entry is what a fresh tuning gives (here: the shipped turbine's, copied)
    import dataclasses
    import json
    data = {k: (v.tolist() if isinstance(v, np.ndarray) else v)
            for k, v in dataclasses.asdict(tuning).items()}
    data["operating"] = [x.tolist() for x in tuning.operating]
    a.write_text(json.dumps(data))
    cached_tuning.cache_clear()
    got = cached_tuning(str(folder), None, ControllerConfig())
    np.testing.assert_array_equal(got.kp, tuning.kp)
    assert got.k_opt == tuning.k_opt
    # any change to a definition file, or to the gains' settings, is another cache entry
    (folder / "turbine.yaml").write_text((folder / "turbine.yaml").read_text() + "\n")
    assert _cache_file(str(folder), None, ControllerConfig()) != a
    assert _cache_file(str(folder), None, ControllerConfig(pitch_damping=0.8)) != a
    cached_tuning.cache_clear()


@pytest.mark.parametrize("data, field", [
    ({"drive": {"controller": "baseline"}}, "drive.mode"),
    ({"drive": {"mode": "free", "controller": "baseline", "pitch_deg": 3.0}}, "drive.pitch_deg"),
    ({"drive": {"mode": "free", "controller": "discon"}}, "drive.control.library"),
    ({"drive": {"mode": "free", "controller": "pid"}}, "drive.controller"),
    ({"drive": {"mode": "free", "controller": "baseline",
                "control": {"above_rated": "speed"}}}, "drive.control.above_rated"),
])
def test_bad_controller_settings_name_the_field(data, field):
    with pytest.raises(DefinitionError) as exc:
        RunConfig.from_dict(data)
    assert exc.value.field == field


def test_controllers_are_for_hawts():
    from loads.config import check_for_turbine
    cfg = RunConfig.from_dict({"turbine": {"name": "xrotor"},
                               "drive": {"mode": "free", "controller": "baseline"}})
    with pytest.raises(DefinitionError, match="HAWT") as exc:
        check_for_turbine(cfg, "vawt")
    assert exc.value.field == "drive.controller"


# ---------------------------------------------------------------------------- DISCON
STUB = r"""
/* A DISCON controller of the Bladed interface: the torque it returns is 1000 x the
   generator speed it was given, the pitch 0.1 rad + the hub wind / 1000; it fails from
   t = 0.1 s when its input file's name says "fail". It records what it received there. */
#include <stdio.h>
#include <string.h>
static int calls = 0;
void DISCON(float *avrSWAP, int *aviFAIL, char *accINFILE, char *avcOUTNAME, char *avcMSG) {
    FILE *f = fopen(accINFILE, "a");
    fprintf(f, "%d %.6f %.6f %.6f %.6f %.6f %.6f %d %d\n", (int)avrSWAP[0], avrSWAP[1],
            avrSWAP[2], avrSWAP[19], avrSWAP[20], avrSWAP[22], avrSWAP[26],
            (int)avrSWAP[60], (int)avrSWAP[49]);
    fclose(f);
    calls++;
    if (strstr(accINFILE, "fail") && avrSWAP[1] >= 0.1f) {
        *aviFAIL = -1; strcpy(avcMSG, "stub: asked to fail"); return; }
    avrSWAP[46] = 1000.0f * avrSWAP[19];
    avrSWAP[44] = 0.1f + avrSWAP[26] / 1000.0f;
    *aviFAIL = 0;
}
"""


@pytest.fixture(scope="module")
def stub_library(tmp_path_factory):
    if shutil.which("gcc") is None:
        pytest.skip("gcc not found: the stub DISCON library cannot be built")
    d = tmp_path_factory.mktemp("discon")
    (d / "stub.c").write_text(STUB)
    subprocess.run(["gcc", "-shared", "-fPIC", "-o", str(d / "libstub.so"), str(d / "stub.c")],
                   check=True)
    ctypes.CDLL(str(d / "libstub.so"))
    return d / "libstub.so", d


def test_discon_exchanges_the_bladed_records(stub_library):
    lib, d = stub_library
    log = d / "received.txt"
    log.write_text("")
    cfg = _case({"speed_m_s": 9.0}, 0.2,
                {"library": str(lib), "parameter_file": str(log), "sample_time_s": 0.04})
    cfg = cfg.replace(drive=cfg.drive.replace(controller="discon"))
    df = simulate(cfg)
    assert df.attrs["status"] == "completed"
    rows = [line.split() for line in log.read_text().splitlines()]
    assert [int(r[0]) for r in rows[:2]] == [0, 1]              # first call, then running
    times = [float(r[1]) for r in rows]
    np.testing.assert_allclose(np.diff(times), 0.04, atol=1e-6)     # every controller step
    assert all(float(r[2]) == pytest.approx(0.04) for r in rows)    # communication interval
    assert all(int(r[7]) == 3 for r in rows)                         # number of blades
    assert all(float(r[6]) == pytest.approx(9.0, rel=1e-6) for r in rows)   # hub wind
    # direct drive: the generator speed is the rotor speed; torque 1000 x speed comes back
    gen = np.array([float(r[3]) for r in rows])
    np.testing.assert_allclose(gen, [float(r[4]) for r in rows], rtol=1e-6)
    demand = df["generatorTorqueDemand"].to_numpy()
    assert demand[-1] == pytest.approx(1000.0 * gen[-1], rel=1e-5)
    assert df["pitchDemand"].iloc[-1] == pytest.approx(0.1 + 9.0 / 1000.0, rel=1e-5)
    # the torque measured at the next call is the one demanded at the last
    assert float(rows[2][5]) == pytest.approx(1000.0 * gen[1], rel=1e-5)


def test_a_failing_controller_stops_the_run_and_keeps_its_records(stub_library):
    lib, d = stub_library
    log = d / "fail.txt"
    log.write_text("")
    cfg = _case({"speed_m_s": 9.0}, 1.0, {"library": str(lib), "parameter_file": str(log)})
    cfg = cfg.replace(drive=cfg.drive.replace(controller="discon"))
    df = simulate(cfg)
    assert df.attrs["status"].startswith("failed at t = 0.1")
    assert "stub: asked to fail" in df.attrs["status"]
    assert 0.05 < df["time"].iloc[-1] < 0.15          # the records up to the failure


def test_a_missing_library_is_one_error(tmp_path):
    cfg = _case({"speed_m_s": 9.0}, 0.2, {"library": str(tmp_path / "nope.so")})
    cfg = cfg.replace(drive=cfg.drive.replace(controller="discon"))
    with pytest.raises(DefinitionError, match="library not found"):
        simulate(cfg)
