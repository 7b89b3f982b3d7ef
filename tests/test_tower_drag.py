"""Tower drag (aero.tower, tower drag_coefficient column): the force law by hand, and a
live-BEM run whose flexible tower deflects and reacts at its clamp as statics say."""
import dataclasses

import exudyn as exu
import numpy as np
import pytest

from aero.tower import tower_drag
from loads.build import build
from loads.hawt import steady_wind
from turbines import load_turbine
from turbines.structure.bodies import BodyOptions


def test_drag_law_by_hand():
    """Cross-flow only: the axial component of the relative wind does not count."""
    wind = np.array([[10.0, 0.0, 3.0], [8.0, 6.0, 0.0]])
    moving = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    f = tower_drag(wind, moving, [6.0, 5.0], [0.6, 0.5], [2.0, 1.0], 1.2)
    np.testing.assert_allclose(f[0], [0.5 * 1.2 * 0.6 * 6.0 * 2.0 * 81.0, 0, 0])
    np.testing.assert_allclose(f[1], 0.5 * 1.2 * 0.5 * 5.0 * 1.0 * 10.0 * np.array([8, 6, 0]))


@pytest.fixture(scope="module")
def runs():
    """IWT-7.5-164, rigid blades parked at feather, cms tower with 30 % fore-aft damping (the
    start-up swing dies out), 12 m/s uniform, 12 s: without and with Cd = 0.6 on the tower."""
    iwt = load_turbine("iwt-7.5-164")
    sec = iwt.tower.sections.copy()
    sec["drag_coefficient"] = 0.6
    draggy = dataclasses.replace(iwt, tower=dataclasses.replace(iwt.tower, sections=sec))
    config = steady_wind(wind_speed=12.0, rotor_speed_rpm=0.0, pitch_deg=90.0,
                         blade=BodyOptions(model="rigid"),
                         tower=BodyOptions(model="cms", damping={"fore-aft": 0.3,
                                                                 "side-side": 0.3}),
                         gravity=False, inflow="quasi-steady", duration=12.0, h=0.02)
    out = []
    for defn in (iwt, draggy):
        model, coupling = build(config, defn)
        df = model.run(config.duration_s, h=0.02, on_step=coupling, output_dt=0.1,
                       extra_channels=coupling.channels)
        torque = np.asarray(model.mbs.GetObjectOutput(model.base_joint,
                                                      exu.OutputVariableType.TorqueLocal))
        out.append((df, model.R @ torque, defn))
    return out


def _statics(defn, V=12.0, rho=1.225):
    """Drag per length q(z) = 1/2 rho Cd D V^2 on the undeformed tower, its base moment
    int q z dz and the top deflection by the unit-load method, int M(z) (H - z) / EI dz
    (Euler-Bernoulli, written here)."""
    s = defn.tower.sections
    z = np.linspace(0.0, s["height_m"].iloc[-1], 4001)
    q = 0.5 * rho * 0.6 * np.interp(z, s["height_m"], s["diameter_m"]) * V**2
    ei = np.interp(z, s["height_m"], s["ei_nm2"])
    H = z[-1]
    # M(z) = int_z^H q(zeta) (zeta - z) dzeta
    Q = np.concatenate([[0.0], np.cumsum(0.5 * (q[1:] + q[:-1]) * np.diff(z))])
    QZ = np.concatenate([[0.0], np.cumsum(0.5 * (q[1:] * z[1:] + q[:-1] * z[:-1])
                                          * np.diff(z))])
    M = (QZ[-1] - QZ) - z * (Q[-1] - Q)
    return np.trapezoid(q * z, z), np.trapezoid(M * (H - z) / ei, z), np.trapezoid(q, z)


def test_the_clamp_reacts_and_the_top_deflects_as_statics_say(runs):
    (df0, t0, _), (df1, t1, defn) = runs
    base_moment, top, total = _statics(defn)
    # clamp reaction (Exudyn's joint, independent of the channel summation), about global y
    assert abs(t1[1] - t0[1]) == pytest.approx(base_moment, rel=0.02)
    late = df1["time"] > 8.0
    assert df1["towerDrag_x"][late].mean() == pytest.approx(total, rel=0.02)
    dx = df1["towerTop_displacement_x"][late].mean() - df0["towerTop_displacement_x"][late].mean()
    assert dx == pytest.approx(top, rel=0.05)
    dm = (df1["towerBottom_bendingMoment_My"][late].mean()
          - df0["towerBottom_bendingMoment_My"][late].mean())
    assert abs(dm) == pytest.approx(base_moment, rel=0.02)
