"""X-Rotor structure: thin-walled section model, derived blade data, mass properties against
D2.6 Tables 1-2, frames, point masses, and the free rotor's dynamics."""
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from turbines import load_turbine
from turbines.definition import frames
from turbines.definition.thin_walled import D26_MATERIALS, Wall, section_properties
from turbines.errors import DefinitionError
from turbines.structure.bodies import BodyOptions
from turbines.structure.drive import Drive

ROOT = Path(__file__).resolve().parents[1]
#: D2.6 Table 2 (root frame at 25 % chord) and Table 1
TABLE2 = {"upper": dict(mass=40500.0, cg_y=0.7, cg_z=36.4, ixx=81.5e6, iyy=81.4e6),
          "lower": dict(mass=23384.0, cg_y=1.4, cg_z=27.0, ixx=25.1e6, iyy=24.8e6)}
TABLE1 = dict(mass=755000.0, ixx=96.8e6, iyy=89.4e6, izz=7.9e6)


@pytest.fixture(scope="module")
def xrotor():
    return load_turbine("xrotor")


# ---------------------------------------------------------------- thin-walled sections
def _polygon(points, t, mat, cell=0):
    n = len(points)
    return [Wall(tuple(points[i]), tuple(points[(i + 1) % n]), t, mat, (cell,)) for i in range(n)]


def test_thin_walled_tube_closed_form():
    R, t, m = 1.2, 0.01, D26_MATERIALS["triax"]
    th = np.linspace(0, 2 * np.pi, 721)[:-1]
    p = section_properties(_polygon(np.c_[R * np.cos(th), R * np.sin(th)], t, m),
                           [np.pi * R**2])
    assert p.ea == pytest.approx(2 * np.pi * R * t * m.e11_pa, rel=1e-4)
    assert p.ei_chord == pytest.approx(np.pi * R**3 * t * m.e11_pa, rel=1e-4)
    assert p.gj == pytest.approx(2 * np.pi * R**3 * t * m.g12_pa, rel=1e-4)   # Bredt
    assert p.mass == pytest.approx(2 * np.pi * R * t * m.density_kg_m3, rel=1e-4)
    assert p.ri_chord == pytest.approx(R / np.sqrt(2), rel=1e-4)


def test_thin_walled_two_cell_box():
    """A symmetric box split by a middle web: by symmetry the web carries no torsional shear
    flow, so GJ equals the one-cell Bredt value 4 A^2 G / oint ds/t; EI of the flanges is
    E t b (h/2)^2 * 2 plus the webs' E t h^3 / 12."""
    b, h, t = 2.0, 0.6, 0.02
    m = D26_MATERIALS["uni_cf"]
    w = [Wall((0, -h / 2), (b / 2, -h / 2), t, m, (0,)),
         Wall((b / 2, -h / 2), (b, -h / 2), t, m, (1,)),
         Wall((b, -h / 2), (b, h / 2), t, m, (1,)), Wall((b, h / 2), (b / 2, h / 2), t, m, (1,)),
         Wall((b / 2, h / 2), (0, h / 2), t, m, (0,)), Wall((0, h / 2), (0, -h / 2), t, m, (0,)),
         Wall((b / 2, -h / 2), (b / 2, h / 2), t, m, (0, 1))]
    p = section_properties(w, [b * h / 2, b * h / 2])
    gj_bredt = 4 * (b * h) ** 2 * m.g12_pa / (2 * (b + h) / t)
    assert p.gj == pytest.approx(gj_bredt, rel=1e-9)
    ei = m.e11_pa * (2 * t * b * (h / 2) ** 2 + 3 * t * h**3 / 12)
    assert p.ei_chord == pytest.approx(ei, rel=1e-9)
    assert p.elastic_centre[0] == pytest.approx(b / 2, abs=1e-12)


def test_thin_walled_rejects_bad_wall():
    with pytest.raises(ValueError, match="thickness"):
        section_properties([Wall((0, 0), (1, 0), -0.01, D26_MATERIALS["biax"])])


# ---------------------------------------------------------------- derived data
def test_derive_xrotor_reproduces_committed_files(tmp_path):
    subprocess.run([sys.executable, str(ROOT / "tools/derive_xrotor.py"), str(tmp_path)],
                   check=True, capture_output=True)
    for blade in ("upper", "lower", "upper-stiff", "lower-stiff", "upper-off-harmonic",
                  "lower-off-harmonic"):
        new = (tmp_path / blade / "structure.csv").read_text().splitlines()
        old = (ROOT / "turbines/data/xrotor" / blade / "structure.csv").read_text().splitlines()
        assert len(new) == len(old), blade
        # the header and column names exactly; the numbers to round-off (numpy releases
        # differ in the last digit of a sum: 12578943217.224731 against ...22473)
        assert [x for x in new if not x[:1].isdigit()] == \
            [x for x in old if not x[:1].isdigit()], blade
        rows = [(a, b) for a, b in zip(new, old) if a[:1].isdigit()]
        assert rows, blade
        for a, b in rows:
            assert np.array(a.split(","), float) == pytest.approx(
                np.array(b.split(","), float), rel=1e-12, abs=0.0), (blade, a, b)
    for part in ("tower", "cross_arm"):              # the steel tubes
        new, old = (pd.read_csv(p / part / "sections.csv", comment="#")
                    for p in (tmp_path, ROOT / "turbines/data/xrotor"))
        assert list(new.columns) == list(old.columns) and (new["material"] == old["material"]).all()
        num = new.columns.drop("material")
        assert new[num].to_numpy() == pytest.approx(old[num].to_numpy(), rel=1e-12), part


def test_stiff_variant_triples_bending_only(xrotor):
    stiff = load_turbine("xrotor", "stiff")
    for g, s in zip(xrotor.groups, stiff.groups):
        a, b = g.blade.structure, s.blade.structure
        np.testing.assert_allclose(b["ei_flap_nm2"], 3 * a["ei_flap_nm2"], rtol=1e-6)
        np.testing.assert_allclose(b["ei_edge_nm2"], 3 * a["ei_edge_nm2"], rtol=1e-6)
        for col in ("mass_kg_m", "gj_nm2", "ea_n", "x_m_m"):
            np.testing.assert_array_equal(b[col], a[col])
        assert s.load_points == g.load_points and s.point_masses == g.point_masses


def _table2_from_csv(group):
    """Mass properties about the root in D2.6 axes, integrated in the test from the structure
    CSV alone: Y = chordwise distance behind the pitch axis (25 % chord), Z along the blade."""
    st, geo = group.blade.structure, group.blade.geometry
    s = np.linspace(0, group.length_m, 4001)
    f = {c: np.interp(s, st["r_m"], st[c]) for c in st.columns}
    c = np.interp(s, geo["z_m"], geo["chord_m"])
    m = f["mass_kg_m"]
    # c2 offsets x_* are from half chord towards the leading edge; Y from the pitch axis
    # (25 % chord) towards the trailing edge: Y = 0.25 c - x
    y_m = 0.25 * c - f["x_m_m"]
    y_e = 0.25 * c - f["x_e_m"]
    # int Y^2 dm per length: rotary inertia about the normal axis at the elastic centre,
    # moved to the pitch axis (the mass centre sits y_m - y_e behind the elastic centre)
    y2 = m * (f["ri_y_m"] ** 2 + 2 * y_e * (y_m - y_e) + y_e**2)
    M = np.trapezoid(m, s)
    return dict(mass=M, cg_y=np.trapezoid(m * y_m, s) / M, cg_z=np.trapezoid(m * s, s) / M,
                ixx=np.trapezoid(m * s**2 + y2, s),
                iyy=np.trapezoid(m * s**2 + m * f["ri_x_m"] ** 2, s))


@pytest.mark.parametrize("name", ["upper", "lower"])
def test_blade_mass_properties_match_d26_table2(xrotor, name):
    """Each blade reproduces D2.6 Table 2 within 2 % (mass, CG along and behind the pitch
    axis, Ixx; Iyy too), both integrated here from the CSV and as the Exudyn bodies carry it."""
    from turbines.structure.vawt import rotor_mass_properties
    ref = TABLE2[name]
    mine = _table2_from_csv(xrotor.group(name))
    model = rotor_mass_properties(xrotor).loc[f"{name}1"]
    for key, col in (("mass", "mass_kg"), ("cg_y", "cg_y_m"), ("cg_z", "cg_z_m"),
                     ("ixx", "Ixx_kgm2"), ("iyy", "Iyy_kgm2")):
        assert mine[key] == pytest.approx(ref[key], rel=0.02), key
        assert model[col] == pytest.approx(ref[key], rel=0.02), col
        assert model[col] == pytest.approx(mine[key], rel=0.005), col     # two integrations
    assert abs(model["cg_x_m"]) < 1e-9


def test_rotor_mass_properties_and_central_body(xrotor):
    from turbines.structure.vawt import rotor_mass_properties
    df = rotor_mass_properties(xrotor)
    cb = df.loc["central body"]
    assert cb["mass_kg"] == TABLE1["mass"]
    assert (cb["Ixx_kgm2"], cb["Iyy_kgm2"], cb["Izz_kgm2"]) == (TABLE1["ixx"], TABLE1["iyy"],
                                                               TABLE1["izz"])
    total = TABLE1["mass"] + 2 * (40500 + 23384 + 10000)
    assert df.loc["rotor", "mass_kg"] == pytest.approx(total, rel=1e-3)
    # polar inertia about the axis, by hand: central body + every blade's and point mass's
    # own Izz-equivalent from the lumped model's parts (parallel-axis in the test)
    izz = TABLE1["izz"]
    for name in ("upper", "lower"):
        g = xrotor.group(name)
        R, o = frames.vawt_blade_root_in_rotor(0.0, 20.0, 70.0, g.inclination_rad)
        row = df.loc[f"{name}1"]
        T = frames.D26_ROOT_IN_BLADE_ROOT
        c_b = T @ np.array([row["cg_x_m"], row["cg_y_m"], row["cg_z_m"]])
        J26 = np.array([[row["Ixx_kgm2"], -row["Ixy_kgm2"], -row["Ixz_kgm2"]],
                        [-row["Ixy_kgm2"], row["Iyy_kgm2"], -row["Iyz_kgm2"]],
                        [-row["Ixz_kgm2"], -row["Iyz_kgm2"], row["Izz_kgm2"]]])
        J_root = R @ T @ J26 @ T.T @ R.T
        m, c = row["mass_kg"], R @ c_b
        J_cg = J_root - m * (c @ c * np.eye(3) - np.outer(c, c))
        cr = o + c
        izz += 2 * (J_cg[2, 2] + m * (cr[0] ** 2 + cr[1] ** 2))
        tip = o + R @ np.array([0.0, 0.0, g.length_m])
        izz += 2 * sum(p.mass_kg for p in g.point_masses) * (tip[0] ** 2 + tip[1] ** 2)
    assert df.loc["rotor", "Izz_kgm2"] == pytest.approx(izz, rel=0.005)


def test_cli_info_prints_mass_properties():
    import contextlib
    import io

    from loads.cli import main
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["info", "xrotor"]) == 0
    text = buf.getvalue()
    assert "upper1" in text and "central body" in text and "rotor" in text


# ---------------------------------------------------------------- frames
def test_vawt_blade_root_frames():
    up, o = frames.vawt_blade_root_in_rotor(0.0, 20.0, 70.0, np.radians(30.0))
    np.testing.assert_allclose(up.T @ up, np.eye(3), atol=1e-12)
    assert np.linalg.det(up) == pytest.approx(1.0)
    np.testing.assert_allclose(up[:, 2], [0.5, 0.0, np.sqrt(3) / 2], atol=1e-12)  # up, outward
    np.testing.assert_allclose(up[:, 0], [0.0, 1.0, 0.0], atol=1e-12)   # direction of motion
    np.testing.assert_allclose(o, [20.0, 0.0, 70.0])
    low, _ = frames.vawt_blade_root_in_rotor(np.pi, 20.0, 70.0, np.radians(135.0))
    np.testing.assert_allclose(low[:, 2], [-np.sqrt(0.5), 0.0, -np.sqrt(0.5)], atol=1e-12)
    # pitch: positive turns the leading edge outward (towards n = x_b x z_b at pitch 0)
    p, _ = frames.vawt_blade_root_in_rotor(0.0, 20.0, 70.0, np.radians(30.0), np.radians(5))
    n = np.cross(up[:, 0], up[:, 2])
    assert p[:, 0] @ n == pytest.approx(np.sin(np.radians(5)))
    assert np.degrees(frames.d26_azimuth(np.pi)) == pytest.approx(90.0)   # upwind = D2.6 90 deg


# ---------------------------------------------------------------- definition errors
def _copy(tmp_path):
    dst = tmp_path / "xr"
    shutil.copytree(ROOT / "turbines/data/xrotor", dst)
    return dst


def test_structure_errors_name_the_field(tmp_path):
    import yaml
    dst = _copy(tmp_path)
    raw = yaml.safe_load((dst / "turbine.yaml").read_text())
    bad = dict(raw)
    bad["structure"] = {**raw["structure"], "blades": {**raw["structure"]["blades"]}}
    bad["structure"]["blades"]["lower"] = {**raw["structure"]["blades"]["lower"],
                                           "point_masses": [{"arc_m": 80.0, "mass_kg": 1.0}]}
    (dst / "turbine.yaml").write_text(yaml.safe_dump(bad))
    with pytest.raises(DefinitionError, match=r"point_masses\[0\].arc_m.*beyond"):
        load_turbine(dst)
    bad["structure"]["blades"]["lower"] = {"structure": "missing.csv", "load_points": 67}
    (dst / "turbine.yaml").write_text(yaml.safe_dump(bad))
    with pytest.raises(DefinitionError, match=r"missing\.csv"):
        load_turbine(dst)
    bad["structure"]["blades"] = {"upper": raw["structure"]["blades"]["upper"]}
    (dst / "turbine.yaml").write_text(yaml.safe_dump(bad))
    with pytest.raises(DefinitionError, match=r"structure\.blades\.lower"):
        load_turbine(dst)
    bad["structure"] = {**raw["structure"], "central_body": {**raw["structure"]["central_body"],
                                                             "mass_kg": -5.0}}
    (dst / "turbine.yaml").write_text(yaml.safe_dump(bad))
    with pytest.raises(DefinitionError, match=r"central_body\.mass_kg"):
        load_turbine(dst)


# ---------------------------------------------------------------- dynamics of the rotor
def test_imposed_ramp_and_free_rotor_follow_the_polar_inertia(xrotor):
    """Rigid blades, no gravity, no aerodynamics. During the smooth imposed ramp the drive
    torque is -J dw/dt; at constant speed it vanishes; released with a constant resistant
    torque Q the rotor decelerates at Q / J. J is the polar inertia of the mass-property
    table (which the test above checks by hand)."""
    from turbines.structure.vawt import VawtModel, VawtOptions, rotor_mass_properties
    J = rotor_mass_properties(xrotor).loc["rotor", "Izz_kgm2"]
    m = VawtModel(xrotor, VawtOptions(blade=BodyOptions(model="rigid"), gravity=False,
                                      drive=Drive(omega_rad_s=0.83, ramp_s=4.0)))
    df = m.run(6.0, h=0.01, output_dt=0.01)
    t, w, q = df["time"].to_numpy(), df["rotorSpeed"].to_numpy(), df["driveTorque"].to_numpy()
    mid = (t > 0.5) & (t < 3.5)
    wdot = np.gradient(w, t)
    np.testing.assert_allclose(q[mid], -J * wdot[mid], rtol=0.01, atol=1e-3 * J * wdot.max())
    assert np.abs(q[t > 5.0]).max() < 1e-3 * J * wdot.max()
    assert w[-1] == pytest.approx(0.83, rel=1e-9)
    Q = 2.0e6
    m.release(Q)
    df = m.run(3.0, h=0.01, output_dt=0.01)
    free = df[df["imposed"] == 0]
    assert (free["driveTorque"] == Q).all()
    slope = np.polyfit(free["time"], free["rotorSpeed"], 1)[0]
    assert slope == pytest.approx(-Q / J, rel=1e-3)


@pytest.mark.parametrize("model", ["rigid", "cms", "beam"])
def test_point_mass_enters_every_blade_model(xrotor, model):
    """The secondary-rotor mass on the lower blades is in the Exudyn bodies: the mass each
    body reports includes it."""
    import exudyn as exu

    from turbines.structure.bodies import add_blade
    g = xrotor.group("lower")
    mbs = exu.SystemContainer().AddSystem()
    b = add_blade(mbs, g.blade, BodyOptions(model=model), point_masses=[(70.0, 10000.0)])
    b0 = add_blade(mbs, g.blade, BodyOptions(model=model))
    assert b.mass_kg - b0.mass_kg == pytest.approx(10000.0, rel=1e-9)


def test_cms_damping_set_per_mode(xrotor):
    """mode_damping overrides the family ratios of the first modes: in the body's own
    (mass-orthonormal) modal coordinates its damping matrix is diag(2 zeta omega)."""
    import exudyn as exu

    from turbines.structure.bodies import add_blade
    mbs = exu.SystemContainer().AddSystem()
    b = add_blade(mbs, xrotor.group("upper").blade,
                  BodyOptions(model="cms", mode_damping=(0.02, 0.03, 0.04)))
    V, w = b.modal_vectors, b.omega_modes
    np.testing.assert_allclose(V.T @ b.M_r @ V, np.eye(len(w)), atol=1e-9)
    zeta = np.diag(V.T @ b.D_r @ V) / (2 * w)
    np.testing.assert_allclose(zeta[:3], [0.02, 0.03, 0.04], rtol=1e-9)
    np.testing.assert_allclose(zeta[3:], 0.005, rtol=1e-9)      # the family default
    with pytest.raises(DefinitionError, match=r"mode_damping\[1\]"):
        BodyOptions(model="cms", mode_damping=(0.01, 1.5))


def _settled_tip(model, blade, arcs, force, static_order=1, chord_fraction=0.25):
    """Clamped blade with constant forces at stations ``arcs`` (quarter chord, or the elastic
    axis with ``chord_fraction=None``; global = root frame), heavy damping, run to rest; returns
    (tip displacement, tip twist about z_b [rad])."""
    import exudyn as exu

    from turbines.structure.bodies import add_blade, blade_stations
    from turbines.structure.simulation import SimulationModel
    st = blade_stations(blade, np.append(arcs, blade.arc_length_m), chord_fraction=chord_fraction)
    mbs = exu.SystemContainer().AddSystem()
    b = add_blade(mbs, blade, BodyOptions(model=model, static_order=static_order, damping={
        k: 0.3 for k in ("flap", "edge", "torsion", "axial", "other")}), stations=st)
    b.clamp(mbs)
    mbs.Assemble()

    class Run(SimulationModel):
        def __init__(self):
            self.mbs, self.threads = mbs, 1
            self._init_records()

        def channels(self, time=None):
            return {"time": self.time}

        def channel_units(self, columns):
            return {}
    F = np.vstack([force, np.zeros((1, 3))])
    Run().run(20.0, h=0.02, on_step=lambda m, t: b.apply_loads(mbs, F, np.zeros_like(F)),
              output_dt=5.0)
    s = b.states(mbs)
    rel = s.rotation[-1] @ st.frame[-1].T
    theta = 0.5 * np.array([rel[2, 1] - rel[1, 2], rel[0, 2] - rel[2, 0], rel[1, 0] - rel[0, 1]])
    return s.position[-1] - st.point[-1], float(theta @ s.rotation[-1][:, 2])


@pytest.mark.parametrize("model", ["cms", "beam"])
def test_blade_twist_under_quarter_chord_load_matches_the_torsion_integral(xrotor, model):
    """A uniform 1 kN/m force normal to the chord at the quarter chord twists the clamped upper
    blade (stiff variant) about its elastic axis: by first principles the tip twist is
    int_0^L M_t(s) / GJ(s) ds with M_t(s) = int_s^L f (x_qc - x_ec) ds' (shear centre at the
    elastic centre here). Both bodies match within 5 % (cms +2.8 %; the geometrically exact
    beam gave +18 % until its node frames were aligned with the elastic-axis polyline)."""
    blade = load_turbine("xrotor", "stiff").group("upper").blade
    L = blade.arc_length_m
    arcs = L * (np.arange(72) + 0.5) / 72
    f = 1000.0
    force = np.zeros((72, 3))
    force[:, 1] = -f * L / 72                    # along -y_b = n, perpendicular to the chord
    disp, twist = _settled_tip(model, blade, arcs, force)
    S, geo = blade.structure, blade.geometry
    s = np.linspace(0, L, 4001)
    lever = 0.25 * np.interp(s, geo["z_m"], geo["chord_m"]) - np.interp(s, S["r_m"], S["x_e_m"])
    m_z = -f * lever                                  # about +z_b: (lever, 0, 0) x (0, -f, 0)
    Mt = np.array([np.trapezoid(m_z[i:], s[i:]) for i in range(len(s))])
    ref = np.trapezoid(Mt / np.interp(s, S["r_m"], S["gj_nm2"]), s)
    assert twist == pytest.approx(ref, rel=0.05)
    # and the flap deflection against the cantilever's Timoshenko integrals: bending
    # int int M / EI with M(s) = f (L - s)^2 / 2, plus shear int V / GA with V = f (L - s)
    EI = np.interp(s, S["r_m"], S["ei_flap_nm2"])
    kappa = f * (L - s) ** 2 / 2 / EI
    slope = np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * np.diff(s))])
    w = np.trapezoid(slope, s) + np.trapezoid(f * (L - s) / np.interp(s, S["r_m"],
                                                                      S["ga_flap_n"]), s)
    assert -disp[1] == pytest.approx(w, rel=0.02)


def _midspan_force_case():
    """Stiff upper blade, 100 kN normal to the chord at mid-span; reference tip twist of the
    quarter-chord force: int_0^{L/2} f (x_qc - x_ec) / GJ ds (nothing twists outboard)."""
    blade = load_turbine("xrotor", "stiff").group("upper").blade
    L = blade.arc_length_m
    S, geo = blade.structure, blade.geometry
    s = np.linspace(0, L / 2, 2001)
    lever = 0.25 * np.interp(L / 2, geo["z_m"], geo["chord_m"]) - np.interp(L / 2, S["r_m"],
                                                                            S["x_e_m"])
    ref = np.trapezoid(-1e5 * lever / np.interp(s, S["r_m"], S["gj_nm2"]), s)
    return blade, L, ref, np.array([[0.0, -1e5, 0.0]])


def test_cms_higher_order_static_shapes_for_a_concentrated_force(xrotor):
    """A 100 kN force normal to the chord at mid-span: at the quarter chord it twists the tip by
    the torsion integral of its lever arm; on the elastic axis it must not twist it at all. With
    uniform-load static shapes only, the cms basis gets both wrong (measured -47 %, and a
    spurious 0.14 deg); with static shapes up to (s/L)^2 (static_order=3) the twist is within
    5 % and the spurious twist below 2 % of the reference."""
    blade, L, ref, force = _midspan_force_case()
    _, tw_qc = _settled_tip("cms", blade, np.array([L / 2]), force, static_order=3)
    assert tw_qc == pytest.approx(ref, rel=0.05)
    _, tw_axis = _settled_tip("cms", blade, np.array([L / 2]), force, static_order=3,
                              chord_fraction=None)
    assert abs(tw_axis) < 0.02 * abs(ref)
    _, tw_uniform = _settled_tip("cms", blade, np.array([L / 2]), force, static_order=1)
    assert abs(tw_uniform / ref - 1) > 0.3           # why the option exists


def test_beam_twist_from_a_concentrated_force(xrotor):
    """The geometrically exact beam under the same mid-span point force: the twist of the
    quarter-chord force within 2 % of the torsion integral, none (< 1 %) for the force on the
    elastic axis (it was -0.00087 rad, 13 % of the reference, with node frames along z_b
    instead of the elastic-axis tangent)."""
    blade, L, ref, force = _midspan_force_case()
    _, tw_qc = _settled_tip("beam", blade, np.array([L / 2]), force)
    _, tw_axis = _settled_tip("beam", blade, np.array([L / 2]), force, chord_fraction=None)
    assert tw_qc == pytest.approx(ref, rel=0.02)
    assert abs(tw_axis) < 0.01 * abs(ref)


def test_beam_blades_started_at_speed_warn(xrotor):
    """Undeformed beam blades released at 0.83 rad/s swing to tens of metres at the tip or
    diverge (measured, docs/xrotor.md): building such a model warns and names the option;
    from a ramp it does not."""
    import warnings

    from turbines.structure.vawt import VawtModel, VawtOptions
    with pytest.warns(UserWarning, match="drive.ramp_s"):
        VawtModel(xrotor, VawtOptions(blade=BodyOptions(model="beam"),
                                      drive=Drive(omega_rad_s=0.83)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        VawtModel(xrotor, VawtOptions(blade=BodyOptions(model="beam"),
                                      drive=Drive(omega_rad_s=0.83, ramp_s=20.0)))
