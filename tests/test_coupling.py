"""Time-domain aerodynamics coupled to the turbine model against the steady BEM."""
import dataclasses

import numpy as np
import pytest

from aero.bem import BEMOptions, RotorGeometry, solve
from aero.coupling import UnsteadyBEM
from loads.build import build, simulate
from loads.hawt import AeroCoupling, steady_wind
from loads.stability import blade_aeroelastic_modes
from loads.wind import WindField
from turbines.structure.bodies import BodyOptions
from turbines.structure.drive import Drive
from turbines.structure.hawt import TurbineModel, TurbineOptions

POINTS = [(8.0, 8.55, 0.96), (11.0, 10.0, 0.96), (15.0, 10.0, 10.37)]   # operating curve


def mean_last_revs(df, column, rpm, revs=2):
    T = 60.0 / rpm
    end = df["time"].iloc[-1]
    return df.loc[df["time"] >= end - revs * T - 1e-9, column].mean()


@pytest.mark.parametrize("wind, rpm, pitch", POINTS)
def test_rigid_time_domain_matches_steady_bem(iwt, wind, rpm, pitch):
    """Rigid blades, rigid tower, constant speed and pitch, steady uniform wind, Oye dynamic
    inflow: mean aerodynamic power and thrust within 1 % of the steady BEM (tilt and cone
    included in both)."""
    df = simulate(steady_wind(wind_speed=wind, rotor_speed_rpm=rpm, pitch_deg=pitch,
                                        blade=BodyOptions(model="rigid"), tower=None,
                                        gravity=False, inflow="oye", duration=16.0,
                                        output_dt=0.04))
    steady = solve(RotorGeometry.from_turbine(iwt), wind, rpm * np.pi / 30, np.radians(pitch))
    assert mean_last_revs(df, "aeroPower", rpm) == pytest.approx(steady.power, rel=0.01)
    assert mean_last_revs(df, "rotorThrust", rpm) == pytest.approx(steady.thrust, rel=0.01)
    # the drive constraint absorbs the aerodynamic torque
    assert mean_last_revs(df, "driveTorque", rpm) == pytest.approx(steady.torque, rel=0.01)


@pytest.mark.parametrize("wind, rpm, pitch, shear", [(11.0, 10.0, 0.96, 0.2),
                                                     (8.0, 8.55, 0.96, 0.3)])
def test_sheared_wind_time_domain_matches_steady_bem(iwt, wind, rpm, pitch, shear):
    """Power-law shear: the time domain (heights from the turning stations, induction per
    blade and annulus) against the steady solver's azimuth sectors (36): mean power and thrust
    over two revolutions within 0.3 % (measured 0.00 %); shear lowers the power against
    uniform wind at the same hub speed (the disc mean of a concave profile's cube)."""
    df = simulate(steady_wind(wind_speed=wind, rotor_speed_rpm=rpm, pitch_deg=pitch,
                                        shear=shear, blade=BodyOptions(model="rigid"),
                                        tower=None, gravity=False, inflow="quasi-steady",
                                        duration=16.0, output_dt=0.02))
    rotor = RotorGeometry.from_turbine(iwt)
    omega, p = rpm * np.pi / 30, np.radians(pitch)
    steady = solve(rotor, wind, omega, p, shear=shear, options=BEMOptions(n_azimuth=36))
    assert mean_last_revs(df, "aeroPower", rpm) == pytest.approx(steady.power, rel=0.003)
    assert mean_last_revs(df, "rotorThrust", rpm) == pytest.approx(steady.thrust, rel=0.003)
    assert steady.power < solve(rotor, wind, omega, p).power


def test_free_rotor_with_the_steady_torque_holds_its_speed(iwt):
    """The HAWT form of the torque procedure: a free rotor (rigid blades, 11 m/s, pitch
    0.96 deg) started at 10 rpm against a constant generator torque equal to the steady BEM
    torque keeps its speed within 0.1 % for 30 s (measured -0.08 %). The shaft torque includes
    the airfoil pitching moments (their axes lean off the rotor plane with cone and prebend):
    without them the steady torque was 0.44 % low and the rotor ran away (+0.8 % in 30 s)."""
    steady = solve(RotorGeometry.from_turbine(iwt), 11.0, np.pi / 3, np.radians(0.96))
    model = TurbineModel(iwt, TurbineOptions(blade=BodyOptions(model="rigid"), tower=None,
                                             gravity=False, pitch_deg=0.96,
                                             rotor=Drive("free", 10.0,
                                                             torque_nm=steady.torque)))
    rotor = RotorGeometry.from_turbine(iwt, arcs=model.load_stations.arc)
    coupling = AeroCoupling(model, UnsteadyBEM(rotor, "quasi-steady"),
                            WindField(11.0, 0.0, iwt.layout.hub_height_m))
    df = model.run(30.0, h=0.02, on_step=coupling, output_dt=0.5,
                   extra_channels=coupling.channels)
    assert df.aeroTorque.iloc[0] == pytest.approx(steady.torque, rel=1e-3)
    assert np.abs(df.rotorSpeed / (np.pi / 3) - 1).max() < 1e-3


@pytest.mark.parametrize("yaw_deg", [20.0, -30.0])
def test_yawed_wind_time_domain_matches_steady_bem(iwt, yaw_deg):
    """Yaw misalignment (wind direction about the vertical, tilt acting too): the time domain
    against the steady solver's azimuth sectors (36, no skewed-wake correction in either):
    mean power and thrust over two revolutions within 0.5 % (measured 0.01 %), and the
    power between cos^3 and cos^2 of the misalignment times the aligned rotor's (measured
    cos^2.3 at 11 m/s)."""
    df = simulate(steady_wind(wind_speed=11.0, pitch_deg=0.96,
                                        wind_direction_deg=yaw_deg,
                                        blade=BodyOptions(model="rigid"), tower=None,
                                        gravity=False, inflow="quasi-steady", duration=16.0,
                                        output_dt=0.02))
    rotor = RotorGeometry.from_turbine(iwt)
    steady = solve(rotor, 11.0, np.pi / 3, np.radians(0.96), yaw=np.radians(yaw_deg),
                   options=BEMOptions(n_azimuth=36))
    assert mean_last_revs(df, "aeroPower", 10.0) == pytest.approx(steady.power, rel=0.005)
    assert mean_last_revs(df, "rotorThrust", 10.0) == pytest.approx(steady.thrust, rel=0.005)
    aligned = solve(rotor, 11.0, np.pi / 3, np.radians(0.96)).power
    c = np.cos(np.radians(yaw_deg))
    assert c**3 * aligned < steady.power < c**2 * aligned


def test_skewed_wake_correction_in_the_time_domain_matches_the_steady_solver(iwt):
    """30 deg yaw, rigid blades, quasi-steady inflow, Pitt and Peters' skewed-wake correction
    in both: mean power within 0.5 % of the steady solver's 36 sectors at the same stations
    (measured +0.2 %), the 1P amplitude of the normal force at 60 m within 5 % (measured 2 %),
    and the correction cuts that amplitude by more than 20 % in both (measured 37 / 35 %)."""
    def first_harmonic(x):
        x = np.asarray(x, float)
        return 2 * np.abs(np.fft.rfft(x - x.mean())[1]) / len(x)
    amp = {}
    for skew in (False, True):
        model, coupling = build(steady_wind(
            wind_speed=11.0, pitch_deg=0.96, wind_direction_deg=30.0,
            bem=BEMOptions(skewed_wake=skew), blade=BodyOptions(model="rigid"), tower=None,
            gravity=False, inflow="quasi-steady"))
        df = model.run(18.0, h=0.02, on_step=coupling, output_dt=0.02,
                       extra_channels=coupling.channels)
        rev = df[df.time >= df.time.iloc[-1] - 6.0 + 1e-9].iloc[:300]     # one revolution
        rotor = RotorGeometry.from_turbine(iwt, arcs=model.load_stations.arc)
        steady = solve(rotor, 11.0, np.pi / 3, np.radians(0.96), yaw=np.radians(30.0),
                       options=BEMOptions(n_azimuth=36, skewed_wake=skew))
        j = int(np.argmin(abs(np.asarray(model.load_stations.arc) - 60.0)))
        col = [c for c in df.columns if c.startswith("normalForce_1_")][j]
        amp[skew] = (first_harmonic(rev[col]), first_harmonic(steady.Np[:, j]))
        if skew:
            assert rev.aeroPower.mean() == pytest.approx(steady.power, rel=0.005)
            assert amp[True][0] == pytest.approx(amp[True][1], rel=0.05)
    for k in (0, 1):
        assert amp[True][k] < 0.8 * amp[False][k]


def test_quasi_steady_inflow_is_exact_at_steady_state(iwt):
    df = simulate(steady_wind(wind_speed=11.0, blade=BodyOptions(model="rigid"),
                                        tower=None, gravity=False, inflow="quasi-steady",
                                        duration=10.0, output_dt=0.04))
    steady = solve(RotorGeometry.from_turbine(iwt), 11.0, np.pi / 3, 0.0)
    assert mean_last_revs(df, "aeroPower", 10.0) == pytest.approx(steady.power, rel=1e-3)


def test_stiff_flexible_blade_reproduces_rigid(iwt):
    """A cms blade 100 times stiffer than the IWT blade gives the rigid-blade power."""
    s = iwt.blade.structure.copy()
    for c in ("ea_n", "ei_flap_nm2", "ei_edge_nm2", "gj_nm2", "ga_flap_n", "ga_edge_n"):
        s[c] *= 100.0
    stiff = dataclasses.replace(iwt, blade=dataclasses.replace(iwt.blade, structure=s))
    power = {}
    for model in ("rigid", "cms"):
        m = TurbineModel(stiff, TurbineOptions(blade=BodyOptions(model=model), tower=None,
                                               gravity=False, rotor=Drive("imposed", 10.0)))
        cpl = AeroCoupling(m, UnsteadyBEM(RotorGeometry.from_turbine(stiff,
                                                                     arcs=m.load_stations.arc),
                                          "quasi-steady"), WindField(11.0, 0.0, 120.0))
        df = m.run(12.0, h=0.02, on_step=cpl, output_dt=0.1, extra_channels=cpl.channels)
        power[model] = mean_last_revs(df, "aeroPower", 10.0)
    assert power["cms"] == pytest.approx(power["rigid"], rel=0.002)


def test_zero_wind_parked_rotor_has_no_aerodynamic_torque():
    df = simulate(steady_wind(wind_speed=0.0, rotor_speed_rpm=0.0,
                                        blade=BodyOptions(model="rigid"), tower=None,
                                        gravity=False, duration=1.0))
    assert np.allclose(df["aeroTorque"], 0.0) and np.allclose(df["rotorThrust"], 0.0)


@pytest.mark.parametrize("pitch_deg", [0.0, 90.0])
def test_parked_rotor_in_storm_wind_matches_steady_bem(iwt, pitch_deg):
    """Parked rotor (imposed zero speed), rigid blades, 30 m/s: the time-domain thrust and
    aerodynamic torque settle within 2 % of the steady solver at zero speed (both apply no
    induction where the blades do not turn; the steady value is the mean of 8 azimuths,
    the parked rotor stands at one)."""
    model = TurbineModel(iwt, TurbineOptions(blade=BodyOptions(model="rigid"), tower=None,
                                             gravity=False, pitch_deg=pitch_deg,
                                             rotor=Drive("parked")))
    rotor = RotorGeometry.from_turbine(iwt, arcs=model.load_stations.arc)
    coupling = AeroCoupling(model, UnsteadyBEM(rotor, "quasi-steady"),
                            WindField(30.0, 0.0, iwt.layout.hub_height_m))
    df = model.run(3.0, h=0.02, on_step=coupling, output_dt=0.1,
                   extra_channels=coupling.channels)
    steady = solve(rotor, 30.0, 0.0, np.radians(pitch_deg))
    assert df.rotorThrust.iloc[-1] == pytest.approx(steady.thrust, rel=0.02)
    assert df.aeroTorque.iloc[-1] == pytest.approx(steady.torque, rel=0.02)


def test_aero_channels_and_units():
    df = simulate(steady_wind(wind_speed=9.0, rotor_speed_rpm=9.0,
                                        blade=BodyOptions(model="rigid"), tower=None,
                                        duration=2.0, output_dt=0.5))
    units = df.attrs["units"]
    assert units["aeroPower"] == "W" and units["rotorThrust"] == "N"
    alpha = [c for c in df.columns if c.startswith("alpha_1_")]
    assert len(alpha) == 30 and all(units[c] == "rad" for c in alpha)
    assert all(units[c] == "N/m" for c in df.columns if c.startswith("normalForce_"))
    assert df.attrs["status"] == "completed"
    assert not any(c.startswith("alpha_2_") for c in df.columns)


def test_station_channels_of_chosen_blades(iwt):
    """station_channel_blades=(1, 3): per-station channels of both. Blade 3 passes through
    blade 1's azimuths a third (or two thirds) of a revolution later, so in steady wind its
    normal force at 60 m is blade 1's shifted by that time (the tilt makes it vary over the
    revolution, by several %); blade 4 is refused."""
    rpm = 9.0
    df = simulate(steady_wind(wind_speed=9.0, rotor_speed_rpm=rpm,
                                        blade=BodyOptions(model="rigid"), tower=None,
                                        gravity=False, inflow="quasi-steady", duration=14.0,
                                        output_dt=0.02, station_channel_blades=(1, 3)))
    assert len([c for c in df.columns if c.startswith("alpha_3_")]) == 30
    assert not any(c.startswith("alpha_2_") for c in df.columns)
    tag = min((c[len("normalForce_1_"):] for c in df.columns if c.startswith("normalForce_1_")),
              key=lambda t: abs(float(t[:-1]) - 60.0))
    t = df.time.to_numpy()
    n1, n3 = df[f"normalForce_1_{tag}"].to_numpy(), df[f"normalForce_3_{tag}"].to_numpy()
    sel = t >= 7.0
    assert np.ptp(n1[sel]) > 0.02 * n1[sel].mean()              # a 1P variation to follow
    T = 60.0 / rpm
    err = min(np.abs(np.interp(t[sel] - lag, t, n1) - n3[sel]).max() for lag in (T / 3, 2 * T / 3))
    assert err < 0.05 * np.ptp(n1[sel])
    with pytest.raises(ValueError, match="station_blades"):
        build(steady_wind(blade=BodyOptions(model="rigid"), tower=None,
                                         station_channel_blades=(4,)))


@pytest.mark.parametrize("model", ["rigid", "cms", "beam"])
def test_states_ahead_predict_the_integrated_motion(iwt, model):
    """blade_state_arrays(lead): the stations moved ahead by a second-order Taylor step match
    the states Exudyn integrates over that time (vibrating blades 2 s after the start, cms
    tower, 10 rpm) far better than the present ones do: the error is a small fraction of the
    change (rotation: the high-frequency modes of the cms basis limit it to ~7 %)."""
    m = TurbineModel(iwt, TurbineOptions(blade=BodyOptions(model=model),
                                         rotor=Drive("imposed", 10.0)))
    m.run(2.0, h=0.01)
    lead = 0.02
    now, ahead = m.blade_state_arrays(), m.blade_state_arrays(lead)
    m.run(lead, h=0.002)
    after = m.blade_state_arrays()
    for field, bound in (("position", 1e-3), ("velocity", 0.05), ("rotation", 0.1)):
        err = np.abs(getattr(ahead, field) - getattr(after, field)).max()
        change = np.abs(getattr(now, field) - getattr(after, field)).max()
        assert err < bound * change, (field, err, change)


def test_root_moment_channels_do_not_depend_on_the_load_lead():
    """Rigid blades (their motion is exact at any step): the mean root moments recovered by
    force summation at h = 0.04 s equal those at 0.01 s. The mid-step loads act on blades
    turned on by Omega h / 2; used at the present arms unturned they put 2 % of error in the
    mean edgewise moment at 0.04 s."""
    means = {}
    for h in (0.04, 0.01):
        df = simulate(steady_wind(wind_speed=11.0, blade=BodyOptions(model="rigid"),
                                            tower=None, duration=12.0, h=h, output_dt=0.04))
        d = df[df.time >= 6.0]
        means[h] = (d.bladeRootBending_Mx_1.mean(), d.bladeRootBending_My_1.mean())
    assert means[0.04][0] == pytest.approx(means[0.01][0], rel=0.002)
    assert means[0.04][1] == pytest.approx(means[0.01][1], rel=0.002)


@pytest.mark.slow
def test_midstep_loads_double_the_usable_step():
    """cms blades and tower, gravity, live BEM (Oye), 11 m/s, 60 s: with loads evaluated at
    mid-step, h = 0.04 s reproduces h = 0.01 s over the last 24 s (mean power and thrust,
    standard deviations of the flap and torsion root moments). Loads from the step's start
    state at h = 0.04 s do not (their half-step lag pumps the blade torsion), nor mid-step
    loads with rho_inf = 0.8, under which a nearly undamped 2.9 Hz blade mode grows."""
    stats = {}
    for h, mid, rho in ((0.01, True, 0.6), (0.04, True, 0.6), (0.04, False, 0.6),
                        (0.04, True, 0.8)):
        model, coupling = build(steady_wind(wind_speed=11.0, h=h,
                                                           midstep_loads=mid))
        model.spectral_radius = rho
        df = model.run(60.0, h=h, on_step=coupling, output_dt=0.04,
                       extra_channels=coupling.channels)
        d = df[df.time >= 36.0]
        stats[h, mid, rho] = (d.aeroPower.mean(), d.rotorThrust.mean(),
                              d.bladeRootBending_My_1.std(), d.bladeRootTorsion_Mz_1.std())
    ref, mid = stats[0.01, True, 0.6], stats[0.04, True, 0.6]
    assert mid[0] == pytest.approx(ref[0], rel=0.002)
    assert mid[1] == pytest.approx(ref[1], rel=0.002)
    assert mid[2] == pytest.approx(ref[2], rel=0.03)
    assert mid[3] == pytest.approx(ref[3], rel=0.03)
    for bad in (stats[0.04, False, 0.6], stats[0.04, True, 0.8]):
        assert bad[2] / ref[2] > 1.2


@pytest.mark.slow
def test_midstep_loads_hold_h_004_through_a_wind_step():
    """The transient counterpart of the test above: cms blades and tower, gravity, shear 0.2,
    Oye inflow and dynamic stall, 10 rpm, hub wind stepping 8 -> 14 m/s at 20 s. Over 15-40 s
    h = 0.04 s reproduces h = 0.01 s: means of power, thrust and flap root moment within
    0.3 %, their peaks after the step within 1 %, the time series within 5 % (rms) of their
    range (measured: means 0.05 %, peaks 0.2 %, rms 3 %)."""
    runs = {}
    for h in (0.01, 0.04):
        model, coupling = build(steady_wind(
            wind_speed=8.0, shear=0.2, pitch_deg=0.96, dynamic_stall=True, h=h))
        coupling.wind = dataclasses.replace(coupling.wind, step_time=20.0, step_speed=14.0)
        df = model.run(40.0, h=h, on_step=coupling, output_dt=0.04,
                       extra_channels=coupling.channels)
        assert df.attrs["status"] == "completed"
        runs[h] = df[df.time >= 15.0]
    ref, fast = runs[0.01], runs[0.04]
    assert ref.hubWindSpeed.iloc[-1] == 14.0
    for ch in ("aeroPower", "rotorThrust", "bladeRootBending_My_1"):
        r = ref[ch].to_numpy()
        f = np.interp(ref.time, fast.time, fast[ch])
        assert ref[ch].max() > 1.1 * ref[ch].iloc[0]           # the step is in the window
        assert f.mean() == pytest.approx(r.mean(), rel=0.003)
        assert f.max() == pytest.approx(r.max(), rel=0.01)
        assert np.sqrt(np.mean((f - r) ** 2)) < 0.05 * np.ptp(r)


def test_linearised_blade_without_wind_is_the_structure():
    """No wind, rotor at rest: the aerodynamic derivatives vanish and the linearised blade has
    the body's own reduced-mode frequencies and the set structural damping (0.5 %)."""
    model, coupling = build(steady_wind(wind_speed=0.0, rotor_speed_rpm=0.0,
                                                       tower=None, gravity=False))
    model.run(0.1, h=0.02, on_step=coupling)
    modes = blade_aeroelastic_modes(model, coupling)
    f_body = model.blades[0].omega_modes[:8] / (2 * np.pi)
    np.testing.assert_allclose(modes.frequency_hz, f_body, rtol=1e-4)
    np.testing.assert_allclose(modes.structural_frequency_hz, f_body, rtol=1e-4)
    np.testing.assert_allclose(modes.damping_ratio, 0.005, rtol=1e-3)
    assert modes.family[0] == "flap" and modes.family[1] == "edge"
    assert modes.attrs["units"]["frequency_hz"] == "Hz"


@pytest.mark.slow
def test_edgewise_damping_of_the_time_domain_against_linearised_aeroelastic_modes():
    """cms blades, 11 m/s, 10 rpm, Oye inflow, h = 0.01 s: a 0.3 s gust of +2 m/s, and the free
    decay of blade 1's edgewise root moment (difference to the undisturbed run, 22-40 s) fitted
    with the first two edge modes. Against the linearised blade
    (``loads.stability.blade_aeroelastic_modes``: linear algebra instead of time integration):
    frequencies within 1.5 %, damping of edge 2 (3.0 Hz) within 0.2 % and of edge 1 within 1 %
    (absolute; measured 0.22 vs 0.35 % and 3.4 vs 2.8 %). Edge 2 keeps less than its 0.5 %
    structural damping in both: the aerodynamic stiffness (twist and flap changing the lift)
    takes more than the aerodynamic damping gives (0.94 % without it), which is why this mode
    needed mid-step loads and rho_inf = 0.6 at h = 0.04 s."""
    from scipy.optimize import curve_fit
    runs = {}
    for gust in (False, True):
        model, coupling = build(steady_wind(
            wind_speed=11.0, pitch_deg=0.96, tower=None, gravity=False, h=0.01))
        if gust:
            coupling.wind = dataclasses.replace(coupling.wind, series=(
                np.array([0.0, 20.0, 20.05, 20.25, 20.3, 100.0]),
                np.array([11.0, 11.0, 13.0, 13.0, 11.0, 11.0])))
        runs[gust] = model.run(40.0, h=0.01, on_step=coupling, output_dt=0.01,
                               extra_channels=coupling.channels)
        if not gust:
            lin = blade_aeroelastic_modes(model, coupling)
            f_lin, z_lin = lin.frequency_hz.to_numpy(), lin.damping_ratio.to_numpy()
            z_lin_noK = blade_aeroelastic_modes(model, coupling,
                                                aero_stiffness=False).damping_ratio.to_numpy()
            assert list(lin.family[:4]) == ["flap", "edge", "flap", "edge"]
    t = runs[True].time.to_numpy()
    sel = t >= 22.0
    y = (runs[True].bladeRootBending_Mx_1 - runs[False].bladeRootBending_Mx_1).to_numpy()[sel]
    tt = t[sel] - 22.0
    e1 = int(np.argmin(abs(f_lin - 1.03)))      # the first edge mode, then edge 2 near 3 Hz
    e2 = int(np.argmin(abs(f_lin - 3.0)))

    def decay(tt, a1, z1, f1, p1, a2, z2, f2, p2):
        return (a1 * np.exp(-z1 * 2 * np.pi * f1 * tt) * np.cos(2 * np.pi * f1 * tt + p1)
                + a2 * np.exp(-z2 * 2 * np.pi * f2 * tt) * np.cos(2 * np.pi * f2 * tt + p2))
    p, _ = curve_fit(decay, tt, y, p0=[1e5, z_lin[e1], f_lin[e1], 0.0, 1e5, z_lin[e2],
                                       f_lin[e2], 0.0], maxfev=50000)
    assert np.sqrt(np.mean((decay(tt, *p) - y) ** 2)) < 0.1 * np.abs(y).max()
    assert p[2] == pytest.approx(f_lin[e1], rel=0.015)
    assert p[6] == pytest.approx(f_lin[e2], rel=0.015)
    assert p[5] == pytest.approx(z_lin[e2], abs=0.002)
    assert p[1] == pytest.approx(z_lin[e1], abs=0.01)
    assert p[5] < 0.005 and z_lin[e2] < 0.005 and z_lin_noK[e2] > 0.007


@pytest.mark.slow
def test_flexible_blades_cms_against_geometrically_exact_beam():
    """11 m/s, 10 rpm, 9-10 m of tip flap, live BEM: the modal (cms) blades with torsion about
    the elastic centre and Exudyn's geometrically exact beam (which cannot carry a shear-centre
    offset), two independent structural models of the same blade, give the same mean power
    within 0.5 %, thrust and tip flap within 1 % (measured 0.05 %, 0.17 %, 0.3 %). With the
    shear-centre offset of the definition the cms blade twists nose-down under load, which
    lowers the thrust by more than 2 % (measured -5.1 %)."""
    stats = {}
    for name, opts in (("cms", BodyOptions(model="cms")),
                       ("cms-ec", BodyOptions(model="cms", shear_centre=False)),
                       ("beam", BodyOptions(model="beam"))):
        df = simulate(steady_wind(wind_speed=11.0, pitch_deg=0.96, blade=opts,
                                            tower=None, gravity=False, inflow="quasi-steady",
                                            duration=16.0, output_dt=0.1))
        assert df.attrs["status"] == "completed"
        last = df[df.time >= 10.0]
        assert last.tipDeflection_y_1.mean() > 8.0
        stats[name] = (last.aeroPower.mean(), last.rotorThrust.mean(),
                       last.tipDeflection_y_1.mean())
    ec, beam = stats["cms-ec"], stats["beam"]
    assert ec[0] == pytest.approx(beam[0], rel=0.005)
    assert ec[1] == pytest.approx(beam[1], rel=0.01)
    assert ec[2] == pytest.approx(beam[2], rel=0.01)
    assert stats["cms"][1] < 0.98 * ec[1]


def test_stretched_station_frames_are_refused(iwt):
    """Forces are built on the station axes: a frame that is not a rotation (e.g. I + skew of a
    large rotation vector) is an error naming the field, not silently scaled loads."""
    rotor = RotorGeometry.from_turbine(iwt)
    n = rotor.polars.n
    arc = np.linspace(5.0, 75.0, n)
    pos = np.zeros((1, n, 3))
    pos[0, :, 2] = arc
    frames = np.repeat(np.eye(3)[None, None], n, axis=1)
    args = dict(wind_velocity=np.tile([10.0, 0, 0], (1, n, 1)), position=pos,
                velocity=np.zeros((1, n, 3)), hub_centre=np.zeros(3),
                shaft_axis=np.array([1.0, 0, 0]), hub_wind_speed=10.0)
    stretched = frames.copy()
    stretched[0, -1] = np.eye(3) + np.array([[0, 0, 0.3], [0, 0, 0], [-0.3, 0, 0]])
    with pytest.raises(ValueError, match="rotation: station frames must be orthonormal"):
        UnsteadyBEM(rotor, "quasi-steady").loads(0.0, rotation=stretched, **args)
    force, _ = UnsteadyBEM(rotor, "quasi-steady").loads(0.0, rotation=frames, **args)
    assert np.all(np.isfinite(force))
