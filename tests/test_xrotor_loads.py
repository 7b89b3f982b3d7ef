"""X-Rotor loads: azimuth x wind load tables (format, interpolation, generation), their
injection at the blade markers, and D2.6's imposed-rotation torque extraction."""
import contextlib
import io
import json

import numpy as np
import pandas as pd
import pytest

from aero.tables import GroupLoadTable, LoadTables, read_load_tables, streamtube_tables
from aero.vawt import dms, rotors_from_definition
from loads.post import azimuth_bins
from turbines import load_turbine
from turbines.errors import DefinitionError
from turbines.structure.bodies import BodyOptions
from turbines.structure.drive import Drive

W, OMEGA = 12.5, 0.83


@pytest.fixture(scope="module")
def xrotor():
    return load_turbine("xrotor")


@pytest.fixture(scope="module")
def dms_torque(xrotor):
    return sum(dms(r, W, OMEGA).torque for r in rotors_from_definition(xrotor, 40))


@pytest.fixture(scope="module")
def tables(xrotor):
    return streamtube_tables(xrotor, [10.0, W, 15.0], OMEGA)


def _synthetic(n_az=36):
    az = np.radians(np.arange(n_az) * 360.0 / n_az)
    arc = np.array([1.0, 2.0])
    wind = np.array([8.0, 12.0])
    # fn = (1 + point) * cos(psi) * wind, ft = sin(psi) + wind, m = point + 10 * wind
    P, A, V = np.meshgrid(np.arange(2), az, wind, indexing="ij")
    return LoadTables({"g": GroupLoadTable("g", arc, az, wind, np.array([0.5, 0.6]),
                                           (1 + P) * np.cos(A) * V, np.sin(A) + V,
                                           P + 10.0 * V)})


# ---------------------------------------------------------------- file format
def test_table_roundtrip_and_d26_convention(tmp_path):
    t = _synthetic()
    path = t.write(tmp_path / "loads.csv")
    back = read_load_tables(path)["g"]
    ref = t["g"]
    for k in ("arc", "azimuth", "wind", "omega", "fn", "ft", "m"):
        np.testing.assert_allclose(getattr(back, k), getattr(ref, k), atol=1e-9)
    # a table written by another tool in D2.6's convention (wind from 90 deg): shifted 90 deg
    df = pd.read_csv(path, comment="#")
    df["azimuth_deg"] = np.mod(df["azimuth_deg"] - 90.0, 360.0)
    df.to_csv(tmp_path / "d26.csv", index=False)
    d26 = read_load_tables(tmp_path / "d26.csv", azimuth_convention="d26")["g"]
    np.testing.assert_allclose(d26.fn, ref.fn, atol=1e-9)


@pytest.mark.parametrize("breakage, match", [
    (lambda df: df.drop(columns="ft_n_m"), "ft_n_m"),
    (lambda df: df.assign(fn_n_m=df["fn_n_m"].where(df.index != 5, np.nan)), "fn_n_m"),
    (lambda df: df.iloc[:-1], "incomplete"),
    (lambda df: df.assign(azimuth_deg=df["azimuth_deg"].where(df.index != 3, 360.0)),
     "azimuth"),
    (lambda df: df.assign(omega_rad_s=df["omega_rad_s"] + 0.01 * (df["arc_m"] > 1.5)),
     "omega_rad_s"),
    (lambda df: df.assign(wind_m_s=df["wind_m_s"].where(df.index != 0, -1.0)), "wind_m_s"),
])
def test_bad_tables_name_file_and_field(tmp_path, breakage, match):
    path = _synthetic().write(tmp_path / "loads.csv")
    df = breakage(pd.read_csv(path, comment="#"))
    bad = tmp_path / "bad.csv"
    df.to_csv(bad, index=False)
    with pytest.raises(DefinitionError, match=match) as exc:
        read_load_tables(bad)
    assert "bad.csv" in str(exc.value)


def test_missing_table_file_and_unknown_convention(tmp_path):
    with pytest.raises(DefinitionError, match="not found"):
        read_load_tables(tmp_path / "nope.csv")
    path = _synthetic().write(tmp_path / "loads.csv")
    with pytest.raises(DefinitionError, match="azimuth_convention"):
        read_load_tables(path, azimuth_convention="adams")


# ---------------------------------------------------------------- interpolation
def test_periodic_azimuth_and_linear_wind_interpolation():
    t = _synthetic(36)["g"]            # 10 deg grid
    # between 350 deg and 360 = 0 deg (wrap), at the tabulated wind 12 m/s, by hand
    psi = np.radians(356.0)
    fn, ft, _m = t.evaluate(psi, wind=12.0)
    w = 6.0 / 10.0
    f350, f0 = np.cos(np.radians(350.0)), 1.0
    assert fn[1] == pytest.approx(2 * 12.0 * ((1 - w) * f350 + w * f0), rel=1e-12)
    assert ft[0] == pytest.approx((1 - w) * np.sin(np.radians(350.0)) + 12.0, rel=1e-12)
    # periodic: psi and psi + 2 pi k agree; negative azimuths too
    np.testing.assert_allclose(t.evaluate(psi - 4 * np.pi, 12.0)[0], fn, rtol=1e-12)
    # linear in wind between 8 and 12 m/s: m = point + 10 V exactly
    _, _, m10 = t.evaluate(np.radians(20.0), wind=10.0)
    np.testing.assert_allclose(m10, [100.0, 101.0], rtol=1e-12)
    # vectorised over blades: one row per azimuth
    fns = t.evaluate(np.radians([20.0, 200.0]), 12.0)[0]
    assert fns.shape == (2, 2)
    np.testing.assert_allclose(fns[1], t.evaluate(np.radians(200.0), 12.0)[0])
    with pytest.raises(ValueError, match="outside"):
        t.evaluate(0.0, wind=20.0)


def test_generated_tables_integrate_to_the_streamtube_torque(xrotor, tables, dms_torque):
    """By hand from the tables: B x azimuth mean of sum (r F_t + M cos(delta)) L over the
    load points equals the double-multiple streamtube torque within 0.5 % (slices
    interpolated to the points)."""
    total = 0.0
    for g in xrotor.groups:
        t = tables[g.name]
        _fn, ft, m = (a[:, :, 1] for a in (t.fn, t.ft, t.m))           # 12.5 m/s column
        r = g.root[0] + t.arc * np.sin(g.inclination_rad)
        L = g.length_m / len(t.arc)
        per_az = (r[:, None] * ft + m * np.cos(g.inclination_rad)).sum(0) * L
        total += g.count * per_az.mean()
    assert total == pytest.approx(dms_torque, rel=0.005)
    assert tables["upper"].omega[1] == OMEGA and len(tables["upper"].arc) == 72
    assert len(tables["lower"].arc) == 67
    assert np.degrees(np.diff(tables["upper"].azimuth)).max() <= 5.0 + 1e-9


# ---------------------------------------------------------------- injection
def test_tabulated_loads_directions_and_frames(xrotor, tables):
    """At a rigid rotor: the force on each point is L (ft e_psi + fn n) with the blade's own
    azimuth, identical in the deformed and undeformed frames; the model's aero torque is the
    sum of r x F about the axis."""
    from loads.vawt import TabulatedLoads
    from turbines.structure.vawt import VawtModel, VawtOptions
    m = VawtModel(xrotor, VawtOptions(blade=BodyOptions(model="rigid"),
                                      drive=Drive(azimuth_deg=30.0), gravity=False))
    c = TabulatedLoads(m, tables, W, frame="deformed")
    c(m, 0.0)
    f_def = [f.copy() for f in c.blade_forces]
    cu = TabulatedLoads(m, tables, W, frame="undeformed")
    cu(m, 0.0)
    for a, b in zip(f_def, cu.blade_forces):
        np.testing.assert_allclose(a, b, atol=1e-6 * np.abs(a).max())
    psi0 = np.radians(30.0)
    for info, F, _st in zip(m.info, f_def, m.blade_states()):
        g = xrotor.group(info.group)
        psi = psi0 + info.azimuth_offset
        e_psi = np.array([-np.sin(psi), np.cos(psi), 0.0])
        e_r = np.array([np.cos(psi), np.sin(psi), 0.0])
        d = g.inclination_rad
        n = np.cos(d) * e_r - np.sin(d) * np.array([0.0, 0.0, 1.0])
        fn, ft, _ = tables[info.group].evaluate(psi, W)
        expect = info.length[:, None] * (ft[:, None] * e_psi + fn[:, None] * n)
        np.testing.assert_allclose(F, expect, atol=1e-9 * np.abs(expect).max())
    q = sum(float(np.sum(st.position[:, 0] * F[:, 1] - st.position[:, 1] * F[:, 0]))
            for F, st in zip(f_def, m.blade_states()))
    assert m.aero_torque() == pytest.approx(q, rel=1e-12)


def test_load_table_must_match_the_load_points(xrotor, tables):
    from loads.vawt import TabulatedLoads
    from turbines.structure.vawt import VawtModel, VawtOptions
    m = VawtModel(xrotor, VawtOptions(blade=BodyOptions(model="rigid"),
                                      load_points={"upper": 30}))
    with pytest.raises(ValueError, match="load points"):
        TabulatedLoads(m, tables, W)


# ---------------------------------------------------------------- the D2.6 procedure
def test_cli_torque_rigid_reproduces_the_streamtube_torque(dms_torque, tmp_path):
    """D2.6 procedure with rigid blades (CLI, JSON): the extracted mean torque equals the
    streamtube model's steady torque within 1 %; in the free run with that torque the mean
    speed stays within 0.2 % of 0.83 rad/s over at least 5 revolutions."""
    from loads.cli import main
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["torque", "xrotor", "--wind", "12.5", "--omega", "0.83", "--blades",
                     "rigid", "--json", "--quiet", "--out", str(tmp_path)]) == 0
    out = json.loads(buf.getvalue())
    r = out["results"][0]
    for key in ("mean_torque_Nm", "power_W", "mean_speed_rad_s", "speed_ripple_rad_s",
                "revolutions"):
        assert key in r
    assert r["blade_model"] == "rigid" and r["converged"]
    assert r["mean_torque_Nm"] == pytest.approx(dms_torque, rel=0.01)
    assert r["imposed_torque_Nm"] == pytest.approx(dms_torque, rel=0.01)
    assert r["power_W"] == pytest.approx(r["mean_torque_Nm"] * 0.83, rel=1e-12)
    assert abs(r["mean_speed_rad_s"] - 0.83) <= 0.002 * 0.83
    assert r["revolutions"] >= 5.0
    assert 0 < r["speed_ripple_rad_s"] < 0.1 * 0.83
    # rigid blades start no transient at release: the periodic ripple is the whole one
    assert r["periodic_speed_ripple_rad_s"] == pytest.approx(r["speed_ripple_rad_s"], rel=0.05)
    for name in ("torque_vs_azimuth.png", "torque_speed_history.png", "comparison.csv",
                 "torque_vs_azimuth_rigid.csv", "free_rigid.csv", "summary.json"):
        assert (tmp_path / name).is_file()
    tva = pd.read_csv(tmp_path / "torque_vs_azimuth_rigid.csv", comment="#")
    assert len(tva) == 72 and tva["driveTorque"].mean() == pytest.approx(dms_torque, rel=0.01)


def test_live_streamtube_loads_rigid_rotor(dms_torque):
    """Live streamtube loads on the rigid imposed rotor (induction from the double-multiple
    streamtube model, relative flow from each marker's motion): mean torque over whole
    revolutions within 1 % of the steady streamtube torque."""
    from loads.procedures import TorqueCase, _build, _Integrator
    T = 2 * np.pi / OMEGA
    n = int(round(T / 0.02))                     # live loads: h = 0.02 s, whole revolutions
    h = T / n
    case = TorqueCase(blade="rigid", loads="streamtube", gravity=False, ramp_revolutions=0.0,
                      h=h)
    _, model, coupling = _build(case)
    model.run(0.25 * T, h=h, on_step=coupling)
    step = _Integrator(coupling, h)
    model.run(2 * T, h=h, on_step=step)
    assert step.q_int / (2 * T) == pytest.approx(dms_torque, rel=0.01)
    assert coupling.loads["upper"].solves == 1     # speed held: induction solved once


def test_torque_case_rejects_bad_input():
    from loads.procedures import TorqueCase
    with pytest.raises(ValueError, match="omega"):
        TorqueCase(omega=-1.0)
    with pytest.raises(ValueError, match="loads"):
        TorqueCase(loads="bem")
    with pytest.raises(DefinitionError, match="ancf"):
        from turbines.structure.vawt import VawtOptions
        VawtOptions(blade=BodyOptions(model="ancf"))


def test_periodic_ripple_is_the_synchronous_average():
    """The free run's periodic ripple: a 2P speed oscillation of amplitude a gives 2 a (5 deg
    bins: the peaks at 45 deg fall on a bin edge, each bin's mean of sin over 10 deg of phase
    is 0.995 of the peak); a decaying release transient at a blade mode's frequency (not a
    harmonic: 0.46 Hz, 3.5P), which doubles the max - min, averages out of it."""
    from loads.procedures import periodic_ripple
    a, T = 0.01, 2 * np.pi / OMEGA
    t = np.arange(0.0, 5 * T + 1e-9, 0.04)
    psi = OMEGA * t
    periodic = OMEGA + a * np.sin(2 * psi)
    df = pd.DataFrame({"time": t, "rotorAzimuth": np.mod(psi, 2 * np.pi),
                       "rotorSpeed": periodic})
    edge = (np.cos(np.radians(80)) - 0.0) / np.radians(10)      # mean of sin over 80..90 deg
    assert periodic_ripple(df) == pytest.approx(2 * a * edge, rel=1e-3)
    df["rotorSpeed"] = periodic + 1.5 * a * np.exp(-t / 30.0) * np.sin(2 * np.pi * 0.46 * t)
    assert np.ptp(df["rotorSpeed"]) > 1.8 * 2 * a
    assert periodic_ripple(df) == pytest.approx(2 * a, rel=0.1)
    assert np.isnan(periodic_ripple(df.iloc[:10]))
    # a drift of the mean speed (3 % over the run, a quarter of the ripple per revolution) is not
    # ripple: removed through the revolution means, exactly for a linear one
    df["rotorSpeed"] = periodic + 0.5 * a * t / T
    assert np.ptp(azimuth_bins(df, "rotorSpeed")["rotorSpeed"]) > 1.08 * 2 * a * edge
    assert periodic_ripple(df) == pytest.approx(2 * a * edge, rel=1e-3)


@pytest.mark.slow
def test_periodic_ripple_is_measured_past_the_release_transient():
    """The off-harmonic cms rotor: the periodic ripple of the procedure (free run continued
    6 revolutions with graded damping, then 5 measured) equals that of revolutions 15-20 after
    release at nominal damping, where the edge modes' ring-down (time constant about 7
    revolutions at 0.5 %) has decayed to a tenth, within 3 %; the synchronous average of the
    5-revolution free run alone holds enough of the transient to be 20 % higher. The generator
    law of the continued run holds the speed (a constant torque lets it drift: the rotor under
    tables is unstable in speed)."""
    from loads.procedures import TorqueCase, imposed_rotation_torque, periodic_ripple
    r = imposed_rotation_torque(TorqueCase(blade="cms", variant="off-harmonic"))
    assert r.converged and len(r.ripple_run) > 0
    long = imposed_rotation_torque(TorqueCase(blade="cms", variant="off-harmonic",
                                              ripple_settle_revolutions=0, ripple_revolutions=15))
    run = long.ripple_run
    psi = np.unwrap(run["rotorAzimuth"].to_numpy(float))
    settled = periodic_ripple(run[psi - psi[0] >= 10 * 2 * np.pi])
    assert r.periodic_ripple_rad_s == pytest.approx(settled, rel=0.03)
    assert abs(r.ripple_mean_speed_rad_s / OMEGA - 1) < 0.005
    assert abs(long.ripple_mean_speed_rad_s / OMEGA - 1) < 0.005
    assert periodic_ripple(r.free) > 1.2 * settled


def test_procedure_reports_a_response_that_never_became_periodic():
    """If the imposed revolutions run out before the revolution means settle, the result
    says so (periodic False, converged False) instead of passing off a drifting mean: here
    a tolerance no response can meet."""
    from loads.procedures import TorqueCase, imposed_rotation_torque
    r = imposed_rotation_torque(TorqueCase(blade="rigid", ramp_revolutions=1, min_revolutions=3,
                                           max_revolutions=3, average_revolutions=1,
                                           periodic_tol=1e-15, free_revolutions=1))
    assert r.status == "completed" and len(r.revolution_means) == 3
    assert not r.periodic and not r.converged
    assert r.summary()["periodic"] is False
    ok = imposed_rotation_torque(TorqueCase(blade="rigid", ramp_revolutions=1,
                                            min_revolutions=3, max_revolutions=6,
                                            average_revolutions=1, free_revolutions=1))
    assert ok.periodic


@pytest.mark.slow
def test_flexible_cms_procedure_holds_speed_and_loses_torque(dms_torque):
    """cms blades: the procedure reaches a periodic response, the free run with the
    corrected constant torque keeps the mean speed within 0.2 % over 5 revolutions, and the
    flexible rotor delivers less torque than the rigid one (the blades bend outward by tens
    of metres, which changes where and in which direction the tabulated loads act)."""
    from loads.procedures import TorqueCase, imposed_rotation_torque
    r = imposed_rotation_torque(TorqueCase(blade="cms"))
    assert r.converged and r.status == "completed"
    assert abs(r.mean_speed_rad_s - OMEGA) <= 0.002 * OMEGA and r.revolutions >= 5
    assert r.mean_torque_nm < 0.98 * dms_torque
    assert r.free["tipOutward_upper1"].mean() > 5.0


@pytest.mark.slow
def test_flexible_torque_is_converged_in_the_time_step():
    """The stiff variant (edge modes off the rotor harmonics): the procedure's torque at the
    default h = 0.04 s within 0.1 % of h = 0.02 s (measured 0.04 % with the loads at mid-step;
    0.20 % with step-start frames and step-end azimuth). The baseline blades, whose lower edge
    mode sits on 4P, move by 0.4 % down to 0.01 s (docs/xrotor.md)."""
    from loads.procedures import TorqueCase, imposed_rotation_torque
    q = {h: imposed_rotation_torque(TorqueCase(blade="cms", variant="stiff", h=h)).mean_torque_nm
         for h in (0.04, 0.02)}
    assert q[0.04] == pytest.approx(q[0.02], rel=0.001)


@pytest.mark.slow
def test_cms_and_beam_blades_deflect_alike_under_centrifugal_and_gravity_load():
    """Quasi-static check of the flexible models against each other: after a slow ramp to
    0.83 rad/s without aerodynamic loads, the geometrically exact beam and the linear
    floating-frame cms blade (with centrifugal geometric stiffness) agree on the mean
    outward tip displacement within 2 % for the `stiff` variant (tips move 1.5-5 m). With the
    baseline blades (upper tip 14 m out and 10 m down) the linear model departs from the
    geometrically exact one as the deflection grows (measured +1.0 % upper, +3.9 % lower);
    it must stay within 8 % and the difference must grow with the deflection."""
    from turbines.structure.vawt import VawtModel, VawtOptions
    out = {}
    for variant in ("stiff", None):
        defn = load_turbine("xrotor", variant)
        for model in ("cms", "beam"):
            m = VawtModel(defn, VawtOptions(blade=BodyOptions(model=model),
                                            drive=Drive(ramp_s=20.0)))
            m.scale_blade_damping(10.0)
            df = m.run(30.0, h=0.02, output_dt=0.1)
            last = df[df["time"] > 22.0]
            out[variant, model] = np.array([last["tipOutward_upper1"].mean(),
                                            last["tipOutward_lower1"].mean()])
    rel_stiff = out["stiff", "cms"] / out["stiff", "beam"] - 1
    rel_base = out[None, "cms"] / out[None, "beam"] - 1
    assert np.all(np.abs(rel_stiff) < 0.02)
    assert np.all(np.abs(rel_base) < 0.08)
    assert np.all(np.abs(rel_base) > np.abs(rel_stiff))
    assert out[None, "cms"][0] > 2.5 * out["stiff", "cms"][0]      # EI x 3: about 1/3


def test_a_failed_ripple_run_keeps_the_torque_and_warns(monkeypatch, capsys):
    """The continued free run that measures the periodic ripple fails (here replaced by one
    that diverges): the torque result stands (exit 0, status completed), the ripple is NaN
    with the reason in ``ripple_status`` and one warning line on stderr."""
    import loads.procedures as procedures
    from loads.cli import main
    monkeypatch.setattr(procedures, "ripple_run",
                        lambda *a: ("diverged at t = 99.000 s: SolveDynamic terminated", 1.0,
                                    pd.DataFrame()))
    assert main(["torque", "xrotor", "--blades", "rigid", "--max-revolutions", "3", "--json",
                 "--quiet"]) == 0
    out, err = capsys.readouterr()
    row = json.loads(out)["results"][0]
    assert row["status"] == "completed" and row["mean_torque_Nm"] > 0
    assert row["ripple_status"].startswith("diverged")
    assert np.isnan(row["periodic_speed_ripple_rad_s"])
    warn = [x for x in err.splitlines() if x.startswith("warning: rigid")]
    assert len(warn) == 1 and "SolveDynamic" in warn[0]


def test_a_ripple_measured_off_speed_is_flagged(monkeypatch, capsys):
    """A periodic ripple measured while the free speed had drifted 2.4 % below Omega (the
    tabulated-load free run is unstable in speed, docs/xrotor.md) comes with one warning
    line that says by how much; within 1 % there is none."""
    import loads.procedures as procedures
    from loads.cli import main
    T = 2 * np.pi / 0.81
    t = np.arange(0.0, 5 * T, 0.05)
    drifted = pd.DataFrame({"time": t, "rotorAzimuth": np.mod(0.81 * t, 2 * np.pi),
                            "rotorSpeed": 0.81 + 0.01 * np.sin(2 * 0.81 * t)})
    monkeypatch.setattr(procedures, "ripple_run", lambda *a: ("completed", 1.0, drifted))
    assert main(["torque", "xrotor", "--blades", "rigid", "--max-revolutions", "3", "--json",
                 "--quiet"]) == 0
    out, err = capsys.readouterr()
    row = json.loads(out)["results"][0]
    assert row["ripple_mean_speed_rad_s"] == pytest.approx(0.81, abs=1e-3)
    assert row["periodic_speed_ripple_rad_s"] == pytest.approx(0.02, rel=0.01)
    warn = [x for x in err.splitlines() if x.startswith("warning: rigid")]
    assert len(warn) == 1 and "-2.4 %" in warn[0]
    r = procedures.TorqueResult.__new__(procedures.TorqueResult)
    r.case, r.ripple_mean_speed_rad_s = procedures.TorqueCase(), 0.83 * 1.009
    assert r.ripple_speed_warning() is None


def test_a_damping_step_the_solver_refuses_is_retried_smaller():
    """The graded revolutions of the ripple run start from 10x damping; where the solver
    stops at that step (here a stand-in model that fails above 5x), the same state is
    restored and the step retried at its square root (3.16x), which is reported."""
    from loads.procedures import TorqueCase
    from loads.ripple import ripple_run

    class Model:
        def __init__(self):
            self._records, self.factor, self.restored = [], 1.0, 0

        def scale_blade_damping(self, f):
            self.factor = f

        def save_state(self):
            return len(self._records)

        def restore_state(self, n):
            self.restored += 1
            del self._records[n:]

        def results(self):
            return pd.DataFrame({"step": self._records})

    class Coupling:
        def save_state(self):
            return None

        def restore_state(self, s):
            pass

    model, factors = Model(), []

    def run(duration, integ=True, on_step=None):
        factors.append(model.factor)
        model._records.append(model.factor)
        return "diverged at t = 1 s" if model.factor > 5 else "completed"

    status, used, rec = ripple_run(TorqueCase(blade="cms"), model, Coupling(), run, 1.0,
                                    lambda m: None)
    assert status == "completed" and used == pytest.approx(10**0.5)
    assert model.restored == 1 and factors[0] == 10.0
    assert factors[1] == pytest.approx(10**0.5) and len(factors) == 1 + 6 + 1
    assert len(rec) == 1                       # the measured revolutions' records only
    # an interruption (Ctrl-C) is not a divergence: no retry, no measured revolutions
    model, factors = Model(), []

    def interrupted(duration, integ=True, on_step=None):
        factors.append(model.factor)
        return "interrupted at t = 1.000 s"

    status, used, rec = ripple_run(TorqueCase(blade="cms"), model, Coupling(), interrupted,
                                   1.0, lambda m: None)
    assert status.startswith("interrupted") and factors == [10.0] and model.restored == 0


def test_ctrl_c_in_the_ripple_run_stops_the_comparison(monkeypatch, capsys):
    """Ctrl-C while the periodic ripple is measured (the continued run returns interrupted):
    the torque result of that blade model is kept and reported, the next blade model is not
    started, and the command says so in one line on stderr with exit 1."""
    import loads.procedures as procedures
    from loads.cli import main
    monkeypatch.setattr(procedures, "ripple_run",
                        lambda *a: ("interrupted at t = 99.000 s", 1.0, pd.DataFrame()))
    rc = main(["torque", "xrotor", "--blades", "rigid,cms", "--max-revolutions", "3", "--json",
               "--quiet"])
    out, err = capsys.readouterr()
    rows = json.loads(out)["results"]
    assert rc == 1 and [r["blade_model"] for r in rows] == ["rigid"]
    assert rows[0]["mean_torque_Nm"] > 0 and rows[0]["status"].startswith("interrupted")
    assert [x for x in err.splitlines() if x.strip()] == ["rigid: interrupted at t = 99.000 s"]
