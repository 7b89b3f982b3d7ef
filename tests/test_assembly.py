"""The assembled IWT-7.5-164 against hand calculations (statics, rigid-body dynamics) and the
report (tower frequency)."""
import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import REPO
from reference_beam import blade_axis

from turbines.definition import frames
from turbines.structure.bodies import BodyOptions
from turbines.structure.drive import Drive
from turbines.structure.hawt import TurbineModel, TurbineOptions
from turbines.structure.modal import turbine_modes

G = 9.81
RIGID = BodyOptions(model="rigid")


def blade_mass_points(blade, n=800):
    """Masses and mass-centre positions along the blade, blade-root frame, from the reference
    model's own geometry code (trapezoid weights)."""
    ax = blade_axis(blade, n)
    s = np.linspace(0, blade.arc_length_m, n + 1)
    w = np.gradient(s)
    w[0] *= 0.5
    w[-1] *= 0.5
    return ax["m"] * w, ax["pos"] + ax["d"]


def rna_moment_about_tower_top(defn):
    """g * sum(m x): moment about the tower-top centre (y axis) of the RNA weight, rotor parked
    with blade 1 up, undeflected geometry [N m]."""
    lay = defn.layout
    tilt, cone = np.radians(lay.shaft_tilt_deg), np.radians(lay.cone_deg)
    r_ts, hub = frames.shaft_in_tower_top(tilt, lay.overhang_m, lay.shaft_height_m)
    total = 0.0
    for b in defn.rigid_bodies.values():
        x = b.cg_m[0] if b.frame == "tower_top" else (hub + r_ts @ b.cg_m)[0]
        total += b.mass_kg * x
    m, p = blade_mass_points(defn.blade)
    for k in range(3):
        r_sb, o_sb = frames.blade_root_in_shaft(2 * np.pi * k / 3, lay.hub_radius_m, cone)
        x = (hub[None] + (o_sb[None] + p @ r_sb.T) @ r_ts.T)[:, 0]
        total += (m * x).sum()
    return G * total


def settled_mean(df, column, start):
    return df.loc[df["time"] >= start, column].mean()


def test_yaw_bearing_moment_from_rna_weight(iwt):
    """Rigid tower and blades, parked: the yaw-bearing moment equals g sum(m x) of the RNA."""
    model = TurbineModel(iwt, TurbineOptions(blade=RIGID, tower=None, rotor=Drive("parked")))
    df = model.run(4.0, h=0.02)
    hand = rna_moment_about_tower_top(iwt)
    assert hand < 0                                    # rotor overhang upwind dominates
    assert settled_mean(df, "yawBearing_My", 1.0) == pytest.approx(hand, rel=0.01)


def stiff_tower(defn, factor=1e3):
    s = defn.tower.sections.copy()
    for c in ("ea_n", "ei_nm2", "gj_nm2", "ga_n"):
        s[c] *= factor
    return dataclasses.replace(defn, tower=dataclasses.replace(defn.tower, sections=s))


def test_tower_base_moment_from_rna_weight(iwt):
    """A (very) stiff flexible tower, parked: base moment = RNA weight x overhang (the tower's own
    weight acts on its axis) within 1 %."""
    model = TurbineModel(stiff_tower(iwt), TurbineOptions(blade=RIGID, rotor=Drive("parked")))
    df = model.run(3.0, h=0.01, output_dt=0.01)   # every step: the ~8 Hz transient must not alias
    assert settled_mean(df, "towerBottom_bendingMoment_My", 1.0) == pytest.approx(
        rna_moment_about_tower_top(iwt), rel=0.01)
    # the flexible tower adds the P-delta moment of the deflected RNA (a few per cent)
    flex = TurbineModel(iwt, TurbineOptions(blade=RIGID, rotor=Drive("parked"))).run(
        6.0, h=0.02)
    ratio = (settled_mean(flex, "towerBottom_bendingMoment_My", 2.0)
             / rna_moment_about_tower_top(iwt))
    assert 1.0 < ratio < 1.15


def test_blade_root_moments_gravity_and_centrifugal(iwt):
    """Rigid blades at an imposed 10 rpm, no aerodynamics: root in-plane and out-of-plane
    moments against a hand integration of gravity and centrifugal load over the blade."""
    omega = 10 * np.pi / 30
    model = TurbineModel(iwt, TurbineOptions(blade=RIGID, tower=None,
                                             rotor=Drive("imposed", 10.0)))
    df = model.run(6.0, h=0.01, output_dt=0.25)
    lay = iwt.layout
    tilt, cone = np.radians(lay.shaft_tilt_deg), np.radians(lay.cone_deg)
    g_s = frames.rot_y(tilt).T @ np.array([0.0, 0.0, -G])     # gravity in the shaft frame
    m, p = blade_mass_points(iwt.blade)
    for _, row in df.iloc[2:].iterrows():
        r_sb, o_sb = frames.blade_root_in_shaft(row["azimuth_1"], lay.hub_radius_m, cone)
        x = o_sb + p @ r_sb.T                                   # shaft frame, hub centre origin
        rho = x.copy()
        rho[:, 0] = 0.0                                         # distance from the shaft axis
        f = m[:, None] * (g_s + omega**2 * rho)
        M = r_sb.T @ np.cross(x - o_sb, f).sum(0)               # unpitched root axes
        scale = 6e6
        assert row["bladeRootBending_Mx_1"] == pytest.approx(M[1], abs=0.02 * scale)
        assert row["bladeRootBending_My_1"] == pytest.approx(-M[0], abs=0.02 * abs(M[0]) + 1e4)


def test_free_rotor_decelerates_with_generator_torque(iwt):
    """Free rotor, constant generator torque, no aerodynamics, no gravity: dOmega/dt = -Q/J with
    J the rotor's inertia about the shaft (hub, generator rotor, rigid blades)."""
    Q = 2e6
    model = TurbineModel(iwt, TurbineOptions(blade=RIGID, tower=None, gravity=False,
                                             rotor=Drive("free", 10.0, torque_nm=Q)))
    df = model.run(3.0, h=0.01, output_dt=0.1)
    rates = np.polyfit(df["time"], df["rotorSpeed"], 1)[0]
    m, p = blade_mass_points(iwt.blade)
    lay = iwt.layout
    J = sum(b.inertia_kgm2[0, 0] + b.mass_kg * (b.cg_m[1] ** 2 + b.cg_m[2] ** 2)
            for k, b in iwt.rigid_bodies.items() if b.frame == "shaft" and k != "generator_stator")
    for k in range(3):
        r_sb, o_sb = frames.blade_root_in_shaft(2 * np.pi * k / 3, lay.hub_radius_m,
                                                np.radians(lay.cone_deg))
        x = o_sb + p @ r_sb.T
        J += (m * (x[:, 1] ** 2 + x[:, 2] ** 2)).sum()
    assert rates == pytest.approx(-Q / J, rel=0.02)
    assert df["generatorPower"].iloc[-1] == pytest.approx(Q * df["rotorSpeed"].iloc[-1])


def test_pitch_time_function_turns_the_blades(iwt):
    """A pitch schedule through the pitch bearing: the blade root frame follows the report's
    pitch definition (x_b towards upwind for positive pitch)."""
    def pitch(t):
        return 10.0 * min(t / 1.0, 1.0)
    model = TurbineModel(iwt, TurbineOptions(blade=RIGID, tower=None, gravity=False,
                                             rotor=Drive("parked"), pitch_deg=pitch))
    model.run(1.5, h=0.01)
    lay = iwt.layout
    r_sb, _ = frames.blade_root_in_shaft(0.0, lay.hub_radius_m, np.radians(lay.cone_deg),
                                         np.radians(10.0))
    _, R = model.blades[0].root_frame(model.mbs)
    np.testing.assert_allclose(model.R @ R, frames.rot_y(np.radians(lay.shaft_tilt_deg)) @ r_sb,
                               atol=2e-3)


def test_the_pitch_bearing_frame_set_per_step_equals_an_offset_function(iwt):
    """The moving pitch turns the bearings' joint frame once per step, to the pitch at the
    step's end; a Python offset function that Exudyn evaluates in every Newton iteration (the
    former implementation, rebuilt here) gives the same motion: pitch ramp and back on a
    turning, flexible rotor under gravity."""
    def pitch(t):
        return 6.0 * np.sin(2.0 * t) ** 2
    opts = TurbineOptions(blade=BodyOptions(model="cms"), tower=None, rotor=Drive(
        "imposed", speed_rpm=10.0), pitch_deg=pitch)
    runs = []
    for per_step in (True, False):
        model = TurbineModel(iwt, opts)
        if not per_step:
            model._pitch_driven = False

            def offset(mbs, t, item, params, model=model):
                return [0.0] * 5 + [-np.radians(pitch(t) - model._pitch_built)]
            for joint in model.pitch_joints:
                model.mbs.SetObjectParameter(joint, "offsetUserFunction", offset)
        runs.append(model.run(1.2, h=0.02, output_dt=0.04))
    a, b = runs
    for c in ("bladeRootBending_Mx_1", "bladeRootBending_My_2", "bladeRootTorsion_Mz_3",
              "pitch_1", "tipDeflection_y_1"):
        span = np.ptp(b[c]) + 1e-12
        assert np.abs(a[c] - b[c]).max() <= 1e-8 * max(span, np.abs(b[c]).max()), c
    assert np.ptp(b["pitch_1"]) > np.radians(5.0)              # the pitch did move


@pytest.mark.slow
def test_imposed_speed_gravity_torque(iwt):
    """Flexible tower and blades, smooth ramp to 10 rpm, gravity only: over whole revolutions the
    mean shaft torque vanishes and its 1P content cancels between the blades, while each blade
    root carries the 1P gravity moment m g r_cg cos(tilt)."""
    model = TurbineModel(iwt, TurbineOptions(rotor=Drive("imposed", 10.0, ramp_s=20.0)))
    df = model.run(56.0, h=0.02, output_dt=0.02)
    rev = df[(df["time"] >= 26.0 - 1e-9) & (df["time"] < 56.0 - 1e-9)]     # 5 revolutions
    t = rev["time"].to_numpy()
    w = 10 * np.pi / 30

    def harmonic(x, n):
        return 2 * abs(np.mean(x * np.exp(-1j * n * w * t)))
    m_blade = iwt.blade.mass_kg
    hand = m_blade * G * (iwt.blade.first_mass_moment_kgm / m_blade) * np.cos(np.radians(5.0))
    mx = rev["bladeRootBending_Mx_1"].to_numpy()
    assert harmonic(mx, 1) == pytest.approx(hand, rel=0.03)
    q = rev["driveTorque"].to_numpy()
    assert abs(q.mean()) < 0.01 * hand
    assert harmonic(q, 1) < 0.02 * hand


def test_standstill_turbine_modes(iwt):
    modes = turbine_modes(iwt, rpm=0.0, n_modes=12)
    tower = [m for m in modes if m.label.startswith("tower")][:2]
    for m in tower:
        assert m.frequency_hz == pytest.approx(0.254, rel=0.05)
    labels = [m.label for m in modes]
    assert {"flap 1 collective", "flap 1 cyclic", "edge 1 cyclic"} <= set(labels)
    clamped_flap, clamped_edge = 0.6609, 0.9922                       # cms clamped blade
    for m in modes:
        if m.label.startswith("flap 1"):
            assert m.frequency_hz == pytest.approx(clamped_flap, rel=0.15)
        if m.label.startswith("edge 1"):
            assert m.frequency_hz == pytest.approx(clamped_edge, rel=0.05)


def test_cli_modal_turbine_and_campbell(tmp_path):
    out = subprocess.run([sys.executable, "-m", "loads.cli", "modal", "iwt-7.5-164",
                          "--component", "turbine", "-n", "6", "--json"], capture_output=True,
                         text=True, check=True, cwd=REPO).stdout
    modes = json.loads(out)["modes"]
    assert modes[0]["label"].startswith("tower") and "fixed_frame_hz" in modes[0]
    err = subprocess.run([sys.executable, "-m", "loads.cli", "campbell", "iwt-7.5-164",
                          "--rpm-max", "8", "--rpm-step", "4", "-n", "8", "--out", str(tmp_path)],
                         check=True, capture_output=True, text=True, cwd=REPO).stderr
    assert "campbell: 100%" in err and "3/3 speed" in err      # progress bar with its total
    from loads.results import read_frame
    df = read_frame(tmp_path / "campbell.csv")
    assert sorted(df["rpm"].unique()) == [0.0, 4.0, 8.0]
    assert (tmp_path / "campbell.png").stat().st_size > 10_000
    bw = df[df["label"].str.endswith("BW") & (df["rpm"] == 8.0)]
    fw = df[df["label"].str.endswith("FW") & (df["rpm"] == 8.0)]
    assert len(bw) and len(fw)
    shift = 8 / 60.0
    for frame in (bw, fw):
        sign = -1 if frame is bw else 1
        np.testing.assert_allclose(frame["fixed_frame_hz"] - frame["frequency_hz"], sign * shift)


def test_shaft_torque_from_driving_loads(iwt):
    """Loads along the direction of rotation at the load stations (as a driving aerodynamic
    torque would be), imposed constant speed, rigid parts: the drive constraint reports that
    torque (positive = the rotor delivers it to the drive) and the root in-plane moment carries
    its share."""
    model = TurbineModel(iwt, TurbineOptions(blade=RIGID, tower=None, gravity=False,
                                             rotor=Drive("imposed", 6.0)))
    q_per_m = 2000.0                                      # N/m along the local chord line

    def drive(m, t):
        forces, torque = [], 0.0
        axis = m.shaft_axis
        for st in m.blade_states():
            # direction of rotation at each station: axis x (position - hub centre)
            r = st.position - m.hub_g
            d = np.cross(axis, r)
            d /= np.linalg.norm(d, axis=1)[:, None]
            f = q_per_m * (m.defn.blade.arc_length_m / 30) * d
            forces.append(f)
            torque += (np.cross(r, f) @ axis).sum()
        m.apply_blade_loads(forces)
        m._expected = torque
    df = model.run(2.0, h=0.01, on_step=drive, output_dt=0.1)
    assert df["driveTorque"].iloc[-1] == pytest.approx(model._expected, rel=1e-3)
    assert df["generatorPower"].iloc[-1] == pytest.approx(model._expected * 6 * np.pi / 30,
                                                          rel=1e-3)
    assert df["bladeRootBending_Mx_1"].iloc[-1] > 0       # in-plane moment drives the rotor


def test_sectional_loads_against_outboard_weight(iwt):
    """Parked, rigid tower and blades, blade 1 horizontal (azimuth 90 deg), gravity only: the
    sectional force and moment at arc s are the weight of the blade outboard of s and its
    moment about the section point (hand integration over the reference mass distribution);
    at s = 0 they equal the root loads."""
    sections = (0.0, 20.0, 40.0, 60.0)
    model = TurbineModel(iwt, TurbineOptions(blade=RIGID, tower=None, section_stations=sections,
                                             rotor=Drive("parked", azimuth_deg=90.0)))
    df = model.run(0.2, h=0.02, output_dt=0.1)
    row = df.iloc[-1]
    m, p = blade_mass_points(iwt.blade, 2000)
    arc = np.linspace(0, iwt.blade.arc_length_m, 2001)
    lay = iwt.layout
    r_sb, _o_sb = frames.blade_root_in_shaft(np.pi / 2, lay.hub_radius_m, np.radians(lay.cone_deg))
    R_gb = frames.rot_y(np.radians(lay.shaft_tilt_deg)) @ r_sb       # global <- blade root
    g_b = R_gb.T @ np.array([0.0, 0.0, -G])                           # gravity in root axes
    ref_pts = model._stations.point                                   # body frame points
    n_load = len(model.load_stations.arc)
    for j, s in enumerate(sections):
        out = arc > s
        F = (m[out, None] * g_b).sum(0)
        c = ref_pts[n_load + j]
        M = np.cross(p[out] - c, m[out, None] * g_b).sum(0)
        tag = f"{s:g}m"
        got_F = np.array([row[f"sectionForce_F{a}_1_{tag}"] for a in "xyz"])
        got_M = np.array([row[f"sectionMoment_M{a}_1_{tag}"] for a in "xyz"])
        np.testing.assert_allclose(got_F, F, atol=0.01 * np.linalg.norm(F) + 1.0)
        np.testing.assert_allclose(got_M, M, atol=0.02 * np.linalg.norm(M) + 10.0)
    # the arc-0 section carries the root loads (root axes are unpitched; pitch is 0 here)
    assert row["sectionMoment_Mx_1_0m"] == pytest.approx(-row["bladeRootBending_My_1"], rel=1e-6)
    assert row["sectionMoment_My_1_0m"] == pytest.approx(row["bladeRootBending_Mx_1"], rel=1e-6)


def test_ancf_bodies_are_refused_for_time_integration():
    """ANCF beams have a singular mass matrix in Exudyn 1.13 (their run used to end in
    'diverged at t = 0.1 s'); the options say so before anything is built."""
    from turbines import DefinitionError
    with pytest.raises(DefinitionError, match=r"blade\.model.*ancf"):
        TurbineOptions(blade=BodyOptions(model="ancf"))
    with pytest.raises(DefinitionError, match=r"tower\.model.*ancf"):
        TurbineOptions(tower=BodyOptions(model="ancf"))
