"""The unsteady section model inside the live couplings: configuration switch (YAML, Python,
CLI), the three-quarter-chord kinematics of the X-Rotor's turning blades against the rotor
geometry, state save/restore for the torque procedure's reruns, and the IWT in steady wind
(unsteady vs quasi-steady means within 0.5 %, issue 14)."""
import numpy as np
import pytest

from loads.cli import main
from loads.config import RunConfig
from turbines import load_turbine
from turbines.errors import DefinitionError


@pytest.mark.parametrize("aero, field", [
    ({"model": "streamtube", "unsteady": "theodorsen"}, "unsteady"),
    ({"model": "tabulated", "unsteady": "attached"}, "unsteady"),
    ({"model": "bem", "unsteady": "attached", "dynamic_stall": True}, "unsteady"),
    ({"model": "streamtube", "flow_curvature": True}, "flow_curvature"),   # would be ignored
])
def test_the_switch_is_validated(aero, field):
    with pytest.raises(DefinitionError) as exc:
        RunConfig.from_dict({"turbine": {"name": "xrotor"}, "aero": aero})
    assert field in str(exc.value)


def test_the_switch_reaches_the_couplings_from_yaml_python_and_cli(capsys):
    """YAML and the Python shortcut build couplings that carry the unsteady sections; the CLI
    refuses the switch on tabulated loads (one line, exit 2)."""
    from loads.build import build
    from loads.hawt import steady_wind
    cfg = RunConfig.from_dict({"turbine": {"name": "xrotor"},
                               "aero": {"model": "streamtube", "unsteady": "dynamic-stall"}})
    _, vawt = build(cfg)
    assert [s.model for s in vawt.sections] == ["dynamic-stall"] * 2    # one per blade group
    _, quasi = build(cfg.replace(aero=cfg.aero.replace(unsteady="none")))
    assert quasi.sections is None
    _, hawt = build(steady_wind(unsteady="attached", duration=1.0, tower=None))
    assert hawt.aero.unsteady == "attached"
    rc = main(["torque", "xrotor", "--unsteady", "attached"])      # tabulated loads
    assert rc == 2 and "--unsteady" in capsys.readouterr().err


def _rigid_xrotor(unsteady, flow_curvature, h=0.04):
    from loads.procedures import TorqueCase, _build
    case = TorqueCase(blade="rigid", loads="streamtube", gravity=False, ramp_revolutions=0.0,
                      h=h, unsteady=unsteady, flow_curvature=flow_curvature)
    return _build(case)


@pytest.mark.parametrize("flow_curvature", [False, True])
def test_three_quarter_chord_angle_on_the_turning_rotor(flow_curvature):
    """A rigid blade turning at Omega sees, at its 3/4-chord point, the normal flow changed by
    (c/2) Omega cos(delta) (delta the blade's inclination from the rotor axis): with flow
    curvature on; off, only the motion relative to the rotor counts and alpha_34 = alpha_qc."""
    defn, model, coupling = _rigid_xrotor("attached", flow_curvature)
    model.run(0.4, h=0.04, on_step=coupling)
    omega = model.rotor_speed()
    for group, sec in zip(defn.groups, coupling.sections):     # one set per blade group
        fl = sec.flow
        chord = np.concatenate([i.chord for i in model.info if i.group == group.name])
        shift = 0.5 * chord * omega * np.cos(group.inclination_rad) * flow_curvature
        W = fl.speed
        expected = np.arctan2(W * np.sin(fl.alpha_qc) + shift, W * np.cos(fl.alpha_qc))
        assert np.allclose(fl.alpha_34, expected, atol=1e-5)      # the shift: ~0.1 rad
        if flow_curvature:
            assert np.abs(fl.alpha_34 - fl.alpha_qc).max() > np.radians(1.0)


def test_states_are_saved_and_restored_with_the_structure():
    _, model, coupling = _rigid_xrotor("dynamic-stall", False)
    model.run(0.4, h=0.04, on_step=coupling)
    saved_model, saved = model.save_state(), coupling.save_state()
    x0 = coupling.sections[0]._state["x"].copy()
    model.run(1.0, h=0.04, on_step=coupling)
    assert not np.allclose(coupling.sections[0]._state["x"], x0)
    model.restore_state(saved_model)
    coupling.restore_state(saved)
    assert np.array_equal(coupling.sections[0]._state["x"], x0)


def test_hawt_oye_and_unsteady_are_alternatives():
    from aero.bem import RotorGeometry
    from aero.coupling import UnsteadyBEM
    rotor = RotorGeometry.from_turbine(load_turbine("iwt-7.5-164"))
    with pytest.raises(ValueError, match="alternatives"):
        UnsteadyBEM(rotor, dynamic_stall=True, unsteady="attached")


@pytest.mark.slow
def test_iwt_steady_wind_means_unchanged_by_the_unsteady_model():
    """In steady uniform wind the HAWT blades see nearly constant angles: unsteady and
    quasi-steady mean power and thrust agree within 0.5 % (issue 14)."""
    from loads.build import simulate
    from loads.hawt import steady_wind
    means = {}
    for u in ("none", "attached", "dynamic-stall"):
        df = simulate(steady_wind(wind_speed=10.0, rotor_speed_rpm=9.0, duration=16.0, h=0.04,
                                  unsteady=u, tower=None))
        tail = df[df["time"] >= 8.0]
        means[u] = (tail["aeroPower"].mean(), tail["rotorThrust"].mean())
    for u in ("attached", "dynamic-stall"):
        assert means[u][0] == pytest.approx(means["none"][0], rel=0.005)
        assert means[u][1] == pytest.approx(means["none"][1], rel=0.005)


#: regression guard, not a validation: the documented result (docs/xrotor.md) of the `stiff`
#: cms blades under live loads with dynamic stall, h = 0.02 s (h = 0.01 s: 5390.3 kN m,
#: 0.54 % lower)
STIFF_CMS_DS_NM = 5419.6e3


@pytest.mark.slow
def test_flexible_xrotor_under_live_unsteady_loads_is_periodic():
    """Issue 14: cms blades (`stiff` variant, edge modes off the rotor harmonics) under live
    streamtube loads with dynamic stall reach a periodic response, and the released rotor
    holds 0.83 rad/s within 0.2 % with the extracted torque."""
    from loads.procedures import TorqueCase, imposed_rotation_torque
    res = imposed_rotation_torque(TorqueCase(variant="stiff", blade="cms", loads="streamtube",
                                             unsteady="dynamic-stall"))
    assert res.status == "completed" and res.periodic and res.converged
    assert abs(res.mean_speed_rad_s / 0.83 - 1) < 0.002
    assert res.mean_torque_nm == pytest.approx(STIFF_CMS_DS_NM, rel=0.005)
