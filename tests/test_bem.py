"""BEM against analytic limits, its convergence envelope, and the IWT-7.5-164 report."""
import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import REPO

from aero.bem import (
    PARKED_SPEED_RATIO,
    BEMOptions,
    Elements,
    RotorGeometry,
    buhl_induction,
    glauert_induction,
    solve,
    spera_induction,
)
from aero.operating import operating_curve
from aero.polars import GRID_DEG, PolarTable, StationPolars, read_aerodyn, read_polar_csv, viterna
from turbines.definition import frames

IDEAL = BEMOptions(tip_loss=False, hub_loss=False, drag_in_induction=False, n_azimuth=1)


def flat_polar(n_stations, slope=2 * np.pi):
    """Thin-airfoil lift 2 pi alpha, held beyond +-15 deg; no drag, no moment."""
    a = np.radians(GRID_DEG)
    cl = np.where(np.abs(a) < np.radians(15), slope * a, slope * np.radians(15) * np.sign(a))
    table = PolarTable(a, cl, np.zeros_like(a), np.zeros_like(a), 20.0)
    return StationPolars.blend([table], np.full(n_stations, 20.0))


ALPHA_DESIGN = np.radians(5.0)


def ideal_rotor(tsr=7.0, R=50.0, B=3, alpha_d=ALPHA_DESIGN, n=40):
    """A rotor designed for a = 1/3 everywhere (k = 1/2), blade-element consistent a'."""
    r = np.linspace(0.1 * R, 0.98 * R, n)
    lam_r = tsr * r / R
    phi = np.arctan(2 / 3 / lam_r)
    for _ in range(200):
        kp = np.tan(phi) ** 2 / 2
        ap = kp / (1 - kp)
        phi = np.arctan((2 / 3) / (lam_r * (1 + ap)))
    cl = 2 * np.pi * alpha_d
    sigma = 2 * np.sin(phi) ** 2 / (cl * np.cos(phi))
    chord = sigma * 2 * np.pi * r / B
    twist = phi - alpha_d
    fr = np.array([frames.section_in_blade_root(t) for t in twist])
    pts = np.column_stack([np.zeros(n), np.zeros(n), r])
    width = np.gradient(r)
    return RotorGeometry(points=pts, frames=fr, chord=chord, width=width, polars=flat_polar(n),
                         blades=B, hub_radius=0.0, cone=0.0, tilt=0.0, hub_height=100.0,
                         tip_radius=R)


def test_ideal_rotor_converges_to_betz_induction():
    rotor = ideal_rotor()
    res = solve(rotor, 10.0, 7.0 * 10.0 / 50.0, 0.0, options=IDEAL)
    assert res.all_converged
    np.testing.assert_allclose(res.a, 1 / 3, atol=1e-6)
    np.testing.assert_allclose(np.degrees(res.alpha), 5.0, atol=1e-4)
    # power from the momentum side: dP = 4 pi rho V^3 a' (1 - a) lam_r^2 r dr / ... compare with
    # the blade-element power the solver integrated
    r = res.radius[0]
    dq = 4 * np.pi * 1.225 * 10.0 * (7.0 / 50.0 * 10.0) * res.ap[0] * (1 - res.a[0]) * r**3
    assert res.torque == pytest.approx(np.sum(dq * rotor.width), rel=1e-3)


def test_buhl_branch_is_continuous():
    k = np.linspace(0.5, 0.9, 40001)
    for F in (1.0, 0.7):
        a = buhl_induction(k, np.full_like(k, F))
        assert np.max(np.abs(np.diff(a))) < 1e-4                      # no jump
        da = np.diff(a) / np.diff(k)
        assert np.max(np.abs(np.diff(da))) < 1e-2                      # no kink
    assert buhl_induction(np.array([2 / 3]), np.array([1.0]))[0] == pytest.approx(0.4)


def test_glauert_branch_satisfies_glauerts_thrust_curve():
    """Above a = 0.4 the induction solves 4 k (1 - a)^2 = 0.889 - (0.0203 - (a - 0.143)^2)
    / 0.6427 (Glauert's empirical C_T / F); it meets momentum theory at k = 2/3 within the
    fit's 1e-4, rises monotonically, and equals Buhl's curve for F = 1 to 1e-4."""
    k = np.linspace(0.5, 20.0, 40001)
    a = glauert_induction(k)
    hi = k > 2 / 3
    ct = 0.889 - (0.0203 - (a[hi] - 0.143) ** 2) / 0.6427
    np.testing.assert_allclose(4 * k[hi] * (1 - a[hi]) ** 2, ct, rtol=1e-10)
    np.testing.assert_allclose(a[~hi], k[~hi] / (1 + k[~hi]), rtol=1e-14)
    assert np.all(np.diff(a) > 0)
    eps = 1e-9
    jump = np.diff(glauert_induction(np.array([2 / 3 - eps, 2 / 3 + eps])))[0]
    assert abs(jump) < 1e-4
    np.testing.assert_allclose(a, buhl_induction(k, np.ones_like(k)), atol=1e-4)
    # with tip loss the two corrections part: Buhl's relation carries F in its polynomial
    F = np.full_like(k, 0.5)
    assert np.max(np.abs(buhl_induction(k, F) - a)) > 1e-2


def test_spera_branch_satisfies_its_thrust_relation():
    """Spera's form (a_c = 0.2): 4 k (1 - a)^2 = 4 (a_c^2 + (1 - 2 a_c) a) above a_c,
    continuous in value and slope at k = a_c / (1 - a_c)."""
    ac = 0.2
    k = np.linspace(0.05, 5.0, 40001)
    a = spera_induction(k, ac)
    hi = a > ac + 1e-12
    np.testing.assert_allclose(k[hi] * (1 - a[hi]) ** 2, ac**2 + (1 - 2 * ac) * a[hi],
                               rtol=1e-10)
    k0, e = ac / (1 - ac), 1e-6
    lo, mid, hi_ = spera_induction(np.array([k0 - e, k0, k0 + e]), ac)
    assert mid == pytest.approx(ac, abs=1e-12)
    assert (hi_ - mid) / e == pytest.approx((mid - lo) / e, rel=1e-4)     # no kink


def test_unknown_high_induction_model_is_refused():
    with pytest.raises(ValueError, match="glauret"):
        BEMOptions(high_induction="glauret")
    with pytest.raises(ValueError, match="n_azimuth"):
        BEMOptions(n_azimuth=0)


def test_zero_wind_and_standstill(iwt):
    rotor = RotorGeometry.from_turbine(iwt)
    still = solve(rotor, 0.0, 0.0, 0.0)
    assert still.torque == 0.0 and still.thrust == 0.0 and still.all_converged
    spin = solve(rotor, 0.0, 1.0, 0.0)             # rotor turning in still air
    assert np.isfinite(spin.torque) and spin.torque < 0


def test_convergence_envelope(iwt):
    """Wind 3-30 m/s, pitch -5..90 deg, 0-12 rpm: never NaN, every element converged or
    reported; in the operating region every element converges."""
    rotor = RotorGeometry.from_turbine(iwt)
    bad = []
    for v in (3.0, 8.0, 12.0, 20.0, 30.0):
        for p in (-5.0, 0.0, 10.0, 30.0, 60.0, 90.0):
            for rpm in (0.0, 5.0, 12.0):
                r = solve(rotor, v, rpm * np.pi / 30, np.radians(p))
                for name in ("power", "thrust", "torque"):
                    assert np.isfinite(getattr(r, name)), (v, p, rpm, name)
                assert np.all(np.isfinite(r.a)) and np.all(np.isfinite(r.Np))
                if not r.all_converged:
                    bad.append((v, p, rpm, int((~r.converged).sum())))
                # a physical root everywhere: windmill or propeller state, never the
                # propeller-brake branch (a > 1, flow reversed through the rotor)
                assert np.all(r.a < 1.0) and np.all(r.phi >= 0.0), (v, p, rpm)
                assert r.cp < 16 / 27, (v, p, rpm)
    assert bad == [], bad


@pytest.mark.parametrize("pitch_deg", [0.0, 90.0])
def test_parked_and_idling_rotor_loads_are_bounded_and_continuous(iwt, pitch_deg):
    """Storm wind (30 m/s), parked and spinning up to 1 rpm: every element on a windmill
    root (a < 1, 0 < phi < pi), no induction where the blades do not turn, thrust and torque
    within the no-induction blade-element bound B sum 0.5 rho V^2 c dr max|c_l, c_d| (times r
    for torque, computed here from the polar tables), and no jumps between neighbouring speeds
    (second differences below 3 % of the torque range, 1 % of the thrust). Before: parked at
    pitch 90 deg, 27 MN of thrust and -1.1e11 N m of torque (a propeller-brake root); at
    0.22 rpm a brake root on one element doubled the thrust."""
    rotor = RotorGeometry.from_turbine(iwt)
    V = 30.0
    c_max = np.sqrt((rotor.polars.data[:, :2] ** 2).sum(1)).max(-1)      # per station
    f_max = 0.5 * rotor.air_density * V**2 * rotor.chord * rotor.width * c_max
    r_pts = np.linalg.norm(rotor.points, axis=1)
    rpms = np.arange(0.0, 1.0 + 1e-9, 0.02)
    runs = [solve(rotor, V, n * np.pi / 30, np.radians(pitch_deg)) for n in rpms]
    for n, r in zip(rpms, runs):
        assert r.all_converged, n
        assert np.all(r.a < 1.0) and np.all((r.phi > 0) & (r.phi < np.pi)), n
        assert abs(r.thrust) < rotor.blades * f_max.sum(), n
        assert abs(r.torque) < rotor.blades * (f_max * r_pts).sum(), n
    el = Elements(rotor, V, 0.0, np.radians(pitch_deg), n_azimuth=BEMOptions().n_azimuth)
    still = np.abs(el.Vy) < PARKED_SPEED_RATIO * np.abs(el.Vx)
    assert still.mean() > 0.1
    assert np.all(runs[0].a[still] == 0.0) and np.all(runs[0].ap[still] == 0.0)
    np.testing.assert_allclose(runs[0].phi[still], np.arctan2(el.Vx, el.Vy)[still], atol=1e-12)
    T = np.array([r.thrust for r in runs])
    Q = np.array([r.torque for r in runs])
    assert np.abs(np.diff(T, 2)).max() < 0.01 * np.abs(T).max()
    assert np.abs(np.diff(Q, 2)).max() < 0.03 * np.ptp(Q)


def test_iwt_operating_curve_against_report(iwt):
    points, summary = operating_curve(iwt, np.arange(3.0, 25.1, 1.0))
    assert 11.2 <= summary["rated_wind_m_s"] <= 12.2                 # report 11.7 m/s
    assert summary["rated_tsr"] == pytest.approx(7.31, rel=0.03)      # report lambda_r
    assert 8.0 < summary["optimal_tsr"] < 11.0 and 0.40 < summary["cp_max"] < 0.50
    above = [p for p in points if p["wind_speed_m_s"] > summary["rated_wind_m_s"]]
    for p in above:
        assert p["electrical_power_W"] <= 7542e3 * 1.005
        assert p["rotor_speed_rpm"] == pytest.approx(10.0)
    pitch = [p["pitch_deg"] for p in above]
    assert np.all(np.diff(pitch) > 0)
    below = [p for p in points if p["wind_speed_m_s"] < summary["rated_wind_m_s"]]
    assert all(5.0 - 1e-9 <= p["rotor_speed_rpm"] <= 10.0 + 1e-9 for p in below)
    assert all(p["converged"] for p in points)


def test_cli_steady_json(tmp_path):
    out = subprocess.run([sys.executable, "-m", "loads.cli", "steady", "iwt-7.5-164", "--wind",
                          "6:14:4", "--json", "--plot", str(tmp_path / "pc.png")],
                         capture_output=True, text=True, check=True, cwd=REPO).stdout
    points = json.loads(out)["points"]
    assert [p["wind_speed_m_s"] for p in points] == [6.0, 10.0, 14.0]
    keys = {"wind_speed_m_s", "rotor_speed_rpm", "pitch_deg", "tsr", "aero_power_W",
            "electrical_power_W", "thrust_N", "torque_Nm", "cp", "ct"}
    assert keys <= set(points[0])
    assert (tmp_path / "pc.png").stat().st_size > 10_000


def test_viterna_extension():
    a = np.radians(np.arange(-10.0, 20.5, 0.5))
    cl = 0.1 * np.degrees(a) + 0.2
    cd = 0.01 + 0.0005 * np.degrees(a) ** 2
    table = PolarTable(a, cl, cd, np.zeros_like(a), name="short")
    full = viterna(table, cd_max=1.3)
    assert full.spans_full_circle()
    i = np.argmin(np.abs(full.alpha - np.pi / 2))
    assert full.cd[i] == pytest.approx(1.3, rel=0.02)               # flat plate broadside
    assert abs(full.cl[i]) < 0.05
    j = np.searchsorted(full.alpha, a[-1])
    assert full.cl[j] == pytest.approx(cl[-1], abs=0.05)             # continuous at stall


def test_polar_readers(tmp_path):
    csv = tmp_path / "p.csv"
    csv.write_text("alpha_deg,cl,cd\n-180,0,0.02\n0,0.3,0.01\n180,0,0.02\n")
    t = read_polar_csv(csv)
    assert t.cl[1] == 0.3 and t.cm.tolist() == [0, 0, 0]
    ad = tmp_path / "af.dat"
    ad.write_text("AeroDyn airfoil file\nline 2\nline 3\n1 Number of airfoil tables\n"
                  "1.5 Reynolds (millions)\n0 ctrl\n0 alpha0\n15 stall\n-15 stall\n6.2 slope\n"
                  "1.4 cn\n-0.8 cn\n-2 cd0 alpha\n0.01 cd0\n0 cm0\n"
                  "-180 0 0.02 0\n0 0.25 0.008 -0.05\n180 0 0.02 0\nEOT\n")
    tabs = read_aerodyn(ad)
    assert len(tabs) == 1 and tabs[0].reynolds == pytest.approx(1.5e6)
    assert tabs[0].cl.tolist() == [0.0, 0.25, 0.0] and tabs[0].cm[1] == -0.05
    from aero.polars import PolarError
    with pytest.raises(PolarError, match="missing column 'cd'"):
        (tmp_path / "bad.csv").write_text("alpha_deg,cl\n0,1\n")
        read_polar_csv(tmp_path / "bad.csv")
    with pytest.raises(PolarError, match="not found"):
        read_polar_csv(tmp_path / "none.csv")


def test_reynolds_interpolation():
    """Two tables at Re 1e5 and 1e7: values at the tables, geometric midpoint halfway (linear
    in log Re), clamped outside, any array shape."""
    from aero.polars import ReynoldsPolars
    a = np.radians(np.linspace(-180, 180, 73))
    lo = PolarTable(a, 0.5 * np.sin(2 * a), 0.02 + 0 * a, 0 * a, reynolds=1e5)
    hi = PolarTable(a, 1.0 * np.sin(2 * a), 0.01 + 0 * a, 0 * a, reynolds=1e7)
    rp = ReynoldsPolars([hi, lo])
    alpha = np.radians(np.array([[10.0, 20.0], [30.0, -40.0]]))
    exact = np.sin(2 * alpha)
    for re, k in ((1e5, 0.5), (1e6, 0.75), (1e7, 1.0), (1e9, 1.0), (1e3, 0.5)):
        cl, cd, _ = rp(alpha, re)
        np.testing.assert_allclose(cl, k * exact, atol=2e-3)
        assert cd.shape == alpha.shape
    cl, cd, _ = rp(alpha, np.array([[1e5, 1e7], [1e6, 1e6]]))
    np.testing.assert_allclose(cd, [[0.02, 0.01], [0.015, 0.015]], atol=1e-12)
