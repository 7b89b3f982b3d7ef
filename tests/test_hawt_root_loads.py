"""The HAWT's blade-root channels (force summation, turbines/structure/hawt_channels.py)
against the pitch bearings' reactions in Exudyn (the joints' Lagrange multipliers, a second
computation of the same loads): equal for rigid blades, whose lumps with their own inertias
are the body Exudyn integrates; close for cms blades, whose elastic rotation rates the
summation leaves out."""
import exudyn as exu
import numpy as np
import pytest

from turbines import load_turbine
from turbines.structure.bodies import BodyOptions
from turbines.structure.drive import Drive
from turbines.structure.hawt import TurbineModel, TurbineOptions

#: the signs of a clamp's rotation multipliers (GenericJoint equations z0.y1, z0.x1, x0.y1)
SIGNS = np.array([1.0, -1.0, -1.0])


def _bearing_loads(m, k):
    """Pitch-bearing k's reaction (force, moment about the root) in the unpitched root axes,
    as the channels give them: (F_x, F_y, F_z), (M_x, M_y, M_z) of the channel names."""
    out = exu.OutputVariableType
    F = np.asarray(m.mbs.GetObjectOutput(m.pitch_joints[k], out.ForceLocal))
    M = np.asarray(m.mbs.GetObjectOutput(m.pitch_joints[k], out.TorqueLocal)) * SIGNS
    marker, _R0, _o = m._bearing_markers[k]
    J0 = m._rotor_rotation() @ np.asarray(m.mbs.GetMarkerParameter(marker, "localHT"))[:3, :3]
    Ru = m._rotor_rotation() @ m._root_rotations[k]
    Fr, Mr = Ru.T @ J0 @ F, Ru.T @ J0 @ M
    return Fr, np.array([Mr[1], -Mr[0], Mr[2]])


def _channels(row, n):
    F = np.array([row[f"bladeRootForce_F{a}_{n}"] for a in "xyz"])
    M = np.array([row[f"bladeRootBending_Mx_{n}"], row[f"bladeRootBending_My_{n}"],
                  row[f"bladeRootTorsion_Mz_{n}"]])
    return F, M


@pytest.fixture(scope="module")
def iwt():
    return load_turbine("iwt-7.5-164")


def test_rigid_blade_root_loads_equal_the_pitch_bearing_reactions(iwt):
    """Rigid blades at 10 rpm under gravity, pitched 8 deg: the summation (lumps, their own
    inertias, Euler's terms of the frame) equals the bearing reactions in all six loads; the
    torsion (tens of kN m) carries the propeller moment of the sections' rotary inertia."""
    m = TurbineModel(iwt, TurbineOptions(blade=BodyOptions(model="rigid"), tower=None,
                                         rotor=Drive(speed_rpm=10.0), pitch_deg=8.0))
    row = m.run(1.0, h=0.02, output_dt=0.5).iloc[-1]
    for k in range(3):
        F, M = _channels(row, k + 1)
        Fj, Mj = _bearing_loads(m, k)
        np.testing.assert_allclose(F, Fj, atol=1e-6 * np.linalg.norm(Fj))
        np.testing.assert_allclose(M, Mj, atol=1e-6 * np.linalg.norm(Mj))
        assert abs(Mj[2]) > 1e4                       # torsion present: not vacuous


def test_cms_blade_root_torsion_near_the_pitch_bearing_reaction(iwt):
    """cms blades at 10 rpm under gravity: forces equal the reactions, bending moments within
    1 %, torsion within 8 % of its largest value (measured 1-6 kN m of 105-124 kN m; without
    the lumps' own inertias the summation was 6-16 kN m off)."""
    for pitch in (0.0, 10.0):
        m = TurbineModel(iwt, TurbineOptions(blade=BodyOptions(model="cms"), tower=None,
                                             rotor=Drive(speed_rpm=10.0), pitch_deg=pitch))
        row = m.run(3.0, h=0.02, output_dt=0.5).iloc[-1]
        got = [(_channels(row, k + 1), _bearing_loads(m, k)) for k in range(3)]
        tz = max(abs(Mj[2]) for _, (_, Mj) in got)
        for (F, M), (Fj, Mj) in got:
            np.testing.assert_allclose(F, Fj, atol=1e-6 * np.linalg.norm(Fj))
            np.testing.assert_allclose(M[:2], Mj[:2], atol=0.01 * np.linalg.norm(Mj[:2]))
            assert abs(M[2] - Mj[2]) < 0.08 * tz
