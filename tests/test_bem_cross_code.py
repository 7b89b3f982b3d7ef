"""Cross-code verification of the steady BEM: welib 4.2.1 on the same simplified IWT-7.5-164
inputs (tests/data/welib_iwt_bem), Cp and Ct against tip-speed ratio at three pitch angles."""
import numpy as np
import pytest
from welib_peer import TIP_RADIUS, WELIB_OPTIONS, peer_rotor, reference

from aero.bem import glauert03_induction, solve


@pytest.fixture(scope="module")
def rotor():
    return peer_rotor()


@pytest.mark.parametrize("pitch_deg", [-2.0, 0.0, 2.0])
def test_cp_ct_match_welib_within_half_percent(rotor, pitch_deg):
    ref = reference()
    ref = ref[ref["pitch_deg"] == pitch_deg]
    if pitch_deg == 2.0:
        # at TSR 12 five thick inboard stations (r 17-22 m) have three roots 2.3 deg of inflow
        # apart (their lift falls from 0.72 to 0.53 between alpha 1 and 3 deg); bisection takes
        # the most induced one, welib's fixed point from a = 0.2 another: Cp +0.8 % there
        # (test_multiple_roots_at_tsr12_pitch2 below)
        ref = ref[ref["tsr"] < 12.0]
    wind = 8.0
    cp, ct = [], []
    for lam in ref["tsr"]:
        r = solve(rotor, wind, lam * wind / TIP_RADIUS, np.radians(pitch_deg),
                  options=WELIB_OPTIONS)
        assert r.all_converged
        cp.append(r.cp)
        ct.append(r.ct)
    dcp = np.array(cp) / ref["cp"].to_numpy() - 1
    dct = np.array(ct) / ref["ct"].to_numpy() - 1
    assert np.abs(dcp).max() < 0.005, (ref["tsr"].to_numpy()[np.argmax(np.abs(dcp))], dcp)
    assert np.abs(dct).max() < 0.005, dct


def test_welib_lambda_opt_and_cp_max(rotor):
    from scipy.optimize import minimize_scalar
    res = minimize_scalar(lambda lam: -solve(rotor, 8.0, lam * 8.0 / TIP_RADIUS, 0.0,
                                             options=WELIB_OPTIONS).cp,
                          bounds=(8.5, 10.5), method="bounded", options={"xatol": 1e-3})
    assert -res.fun == pytest.approx(0.4416952, rel=0.005)
    assert res.x == pytest.approx(9.4127, abs=0.15)


def test_glauert03_is_the_fixed_point_of_the_correction():
    """a = C_T / (4 F (1 - a_m (5 - 3 a_m)/4)) with C_T = 4 k F (1 - a)^2, a_m = k / (1 + k)."""
    k = np.linspace(0.01, 5.0, 400)
    a = glauert03_induction(k)
    a_m = k / (1 + k)
    high = a_m > 0.3
    assert np.allclose(a[~high], a_m[~high])
    lhs = a[high] * (1 - a_m[high] * (5 - 3 * a_m[high]) / 4)
    assert np.allclose(lhs, k[high] * (1 - a[high]) ** 2, rtol=1e-12)
    assert np.all(np.diff(a) > 0) and a.max() < 1


def test_multiple_roots_at_tsr12_pitch2(rotor):
    """The one point outside 0.5 %: a station with three roots of Ning's residual in the
    windmill region, each a consistent solution (residual zero, induction from momentum)."""
    from aero.bem import Elements, _state
    el = Elements(rotor, 8.0, 12 * 8.0 / TIP_RADIUS, np.radians(2.0), n_azimuth=1)
    phi = np.radians(np.arange(14.0, 18.5, 0.05))
    f = np.array([_state(el, p, WELIB_OPTIONS)[0][0, 16] for p in phi])
    assert np.count_nonzero(f[:-1] * f[1:] <= 0) == 3


def test_cli_cp_lambda_prints_the_bem_of_the_definition():
    """flexrotor steady --tsr --pitch (plumbing; the physics check is the welib comparison
    above): the pitch x TSR grid in order, Cp = Cq TSR, and each point the steady BEM of the
    definition at that tip-speed ratio (8 m/s reference wind, tilt and cone included)."""
    import json
    import subprocess
    import sys

    from conftest import REPO

    from aero.bem import BEMOptions, RotorGeometry
    from turbines import load_turbine
    out = subprocess.run([sys.executable, "-m", "loads.cli", "steady", "iwt-7.5-164", "--tsr",
                          "9:10:0.5", "--pitch=-1:1:1", "--json", "--quiet"],
                         capture_output=True, text=True, check=True, cwd=REPO).stdout
    pts = json.loads(out)["points"]
    assert [(p["pitch_deg"], p["tsr"]) for p in pts] == [
        (pd, t) for pd in (-1.0, 0.0, 1.0) for t in (9.0, 9.5, 10.0)]
    rotor = RotorGeometry.from_turbine(load_turbine("iwt-7.5-164"))
    for p in pts:
        assert p["cp"] == pytest.approx(p["cq"] * p["tsr"], rel=1e-12)
    p = pts[4]
    r = solve(rotor, 8.0, 9.5 * 8.0 / rotor.tip_radius, 0.0, options=BEMOptions())
    assert (p["cp"], p["ct"]) == pytest.approx((r.cp, r.ct), rel=1e-12)


def test_cli_cp_lambda_warns_beyond_betz(monkeypatch, capsys):
    """A Cp beyond 16/27 (a correction outside its validity) is a warning, not a silent
    number."""
    import json

    import loads.cli as cli
    monkeypatch.setattr(cli, "cp_lambda", lambda *a, **k: [
        {"tsr": 9.0, "pitch_deg": 0.0, "cp": 0.61, "ct": 1.0, "cq": 0.068, "converged": True}])
    assert cli.main(["steady", "iwt-7.5-164", "--tsr", "9", "--pitch", "0", "--json",
                     "--quiet"]) == 0
    out, err = capsys.readouterr()
    assert "Betz" in json.loads(out)["warnings"][0] and err.startswith("warning: Cp 0.610")
