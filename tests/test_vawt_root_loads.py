"""X-Rotor blade-root loads (turbines/structure/vawt_root.py) against independent values: the
rigid blades' statics and steady rotation from D2.6's mass-property table (as the package
reproduces it), a force summation over the flexible blades' lumped masses, and the drive
constraint's torque that the four root loads must balance at every instant."""
import numpy as np
import pytest

from turbines import load_turbine
from turbines.definition import frames
from turbines.structure.bodies import BodyOptions
from turbines.structure.drive import Drive
from turbines.structure.vawt import VawtModel, VawtOptions, rotor_mass_properties

T = frames.D26_ROOT_IN_BLADE_ROOT          # D2.6 root axes -> blade root axes


@pytest.fixture(scope="module")
def xrotor():
    return load_turbine("xrotor")


def _root(df_row, name):
    F = np.array([df_row[f"bladeRootForce_F{a}_{name}"] for a in "xyz"])
    M = np.array([df_row[f"bladeRootMoment_M{a}_{name}"] for a in "xyz"])
    return F, M


def _blade_table(xrotor, name):
    """Mass, CG (3,) and inertia about the root (3, 3) of blade ``name`` with its point
    masses, blade root axes, from the mass-property table (D2.6 axes, products as +int xy dm)."""
    tab = rotor_mass_properties(xrotor)
    rows = tab[tab.index.str.startswith(name)]
    m = rows["mass_kg"].sum()
    cg = (rows["mass_kg"].to_numpy()[:, None] * rows[[f"cg_{a}_m" for a in "xyz"]].to_numpy())
    J = np.zeros((3, 3))
    for _, r in rows.iterrows():
        J += np.array([[r.Ixx_kgm2, -r.Ixy_kgm2, -r.Ixz_kgm2],
                       [-r.Ixy_kgm2, r.Iyy_kgm2, -r.Iyz_kgm2],
                       [-r.Ixz_kgm2, -r.Iyz_kgm2, r.Izz_kgm2]])
    return m, T @ (cg.sum(0) / m), T @ J @ T.T


def test_parked_rigid_blades_carry_their_weight(xrotor):
    """Parked, gravity only: each root carries the blade's weight W (with its point mass) and
    the moment r_cg x W about the pitch point, r_cg from the mass table."""
    m = VawtModel(xrotor, VawtOptions(blade=BodyOptions(model="rigid"),
                                      drive=Drive(omega_rad_s=0.0)))
    row = m.run(0.2, h=0.01, output_dt=0.1).iloc[-1]
    for k, info in enumerate(m.info):
        mass, cg, _J = _blade_table(xrotor, info.name)
        _p0, A = m.blades[k].root_frame(m.mbs)
        W = A.T @ (mass * m.gravity)                      # root axes
        F, M = _root(row, info.name)
        np.testing.assert_allclose(F, W, rtol=1e-6, atol=1e-6 * np.abs(W).max())
        np.testing.assert_allclose(M, np.cross(cg, W), rtol=1e-5,
                                   atol=1e-5 * np.abs(M).max())
        assert np.linalg.norm(M) > 5e6                    # not vacuous: 7-9 MN m


def test_spinning_rigid_blades_carry_the_centrifugal_load(xrotor):
    """Constant speed, no gravity: the d'Alembert load of a rigid blade turning about the
    fixed axis, F = m w^2 r_cg,perp and M_root = m w^2 (s_cg x p0,perp) - w x (J_root w)
    (J about the root from the mass table), against the force summation."""
    w = 0.83
    m = VawtModel(xrotor, VawtOptions(blade=BodyOptions(model="rigid"), gravity=False,
                                      drive=Drive(omega_rad_s=w)))
    row = m.run(0.5, h=0.01, output_dt=0.25).iloc[-1]
    ez = np.array([0.0, 0.0, 1.0])
    for k, info in enumerate(m.info):
        mass, cg, J = _blade_table(xrotor, info.name)
        p0, A = m.blades[k].root_frame(m.mbs)
        axis = A.T @ ez                                          # root axes
        wb, p0b, r_cg = w * axis, A.T @ p0, A.T @ p0 + cg
        F_ref = mass * w**2 * (r_cg - (r_cg @ axis) * axis)     # off the axis
        M_ref = mass * w**2 * np.cross(cg, p0b - (p0b @ axis) * axis) - np.cross(wb, J @ wb)
        F, M = _root(row, info.name)
        # Newton stops at a residual of ~100 N (relative 1e-6 of the step's first residual,
        # which starts from zero accelerations): 1e-4 of the load
        np.testing.assert_allclose(F, F_ref, atol=1e-4 * np.linalg.norm(F_ref))
        np.testing.assert_allclose(M, M_ref, atol=1e-4 * np.linalg.norm(M_ref))
        assert np.linalg.norm(F) > 5e5


def test_flexible_root_loads_against_force_summation_and_the_drive_torque(xrotor):
    """cms blades turning at speed with gravity and constant applied loads at the load
    points. The root forces (the clamps' Lagrange multipliers) equal a force summation
    written here: the blade's lumped masses' gravity minus inertia from their accelerations,
    plus the applied loads. The four root loads' torque about the axis equals the drive
    constraint's reaction at every record (the central body is rigid and turns at the imposed
    constant speed: it takes no axial torque of its own)."""
    m = VawtModel(xrotor, VawtOptions(blade=BodyOptions(model="cms"),
                                      drive=Drive(omega_rad_s=0.83)))
    rng = np.random.default_rng(5)
    forces = [np.column_stack([rng.uniform(-2e3, 2e3, len(i.arc)),
                               rng.uniform(1e3, 8e3, len(i.arc)), np.zeros(len(i.arc))])
              for i in m.info]
    moments = [rng.uniform(-1e3, 1e3, (len(i.arc), 3)) for i in m.info]
    m.apply_blade_loads(forces, moments)
    df = m.run(1.0, h=0.01, output_dt=0.05)
    row = df.iloc[-1]
    for k, info in enumerate(m.info):
        _arc, mass, _pos, acc = m.blades[k].mass_points(m.mbs)
        _p0, A = m.blades[k].root_frame(m.mbs)
        summed = A.T @ ((mass[:, None] * (m.gravity - acc)).sum(0) + forces[k].sum(0))
        F, _M = _root(row, info.name)
        assert np.linalg.norm(F) > 1e6
        np.testing.assert_allclose(F, summed, rtol=1e-6, atol=1e-6 * np.abs(F).max())
    # axial torque balance over the whole run (the blade frames move: each record's)
    ez = np.array([0.0, 0.0, 1.0])
    torque = np.zeros(len(df))
    for j, (_, r) in enumerate(df.iterrows()):
        R = frames.rotor_in_global(r["rotorAzimuth"])
        for info in m.info:
            gr = xrotor.group(info.group)
            Rb, o = frames.vawt_blade_root_in_rotor(info.azimuth_offset, gr.root[0],
                                                    gr.root[1], gr.inclination_rad,
                                                    np.radians(gr.pitch_deg))
            A, p0 = R @ Rb, R @ o          # the clamp keeps the root frame on the rigid body
            F, M = _root(r, info.name)
            torque[j] += ez @ (np.cross(p0, A @ F) + A @ M)
    q = df["driveTorque"].to_numpy()
    assert np.abs(q).max() > 1e7                      # the loads drive the rotor (not vacuous)
    np.testing.assert_allclose(torque, q, rtol=1e-6, atol=1e-6 * np.abs(q).max())


def test_root_forces_on_a_flexible_cross_arm(xrotor):
    """Blades clamped on a flexible (cms) cross arm's tips, whose frames differ from the
    blades' root frames: the root forces, turned from the clamp's frame into the root axes,
    equal the rigid blades' force summation (exact for a rigid body's total force) in the
    root axes while the arm vibrates under gravity at speed."""
    m = VawtModel(xrotor, VawtOptions(blade=BodyOptions(model="rigid"),
                                      cross_arm=BodyOptions(model="cms"),
                                      drive=Drive(omega_rad_s=0.83)))
    assert any(not np.allclose(T_, np.eye(3)) for T_ in m._to_root)    # frames differ
    row = m.run(0.5, h=0.01, output_dt=0.25).iloc[-1]
    for k, info in enumerate(m.info):
        _arc, mass, _pos, acc = m.blades[k].mass_points(m.mbs)
        _p0, A = m.blades[k].root_frame(m.mbs)
        summed = A.T @ (mass[:, None] * (m.gravity - acc)).sum(0)
        F, _M = _root(row, info.name)
        np.testing.assert_allclose(F, summed, atol=1e-4 * np.linalg.norm(summed))
