"""The shared abstractions: drive, mass properties, channel specifications, the coupling's
timing and the BEM kernel, each against a hand result."""
import numpy as np
import pytest

from aero.bem import BEMOptions, momentum_factors, prandtl
from loads.coupling import Coupling
from turbines.channels import Channel, ChannelSet
from turbines.errors import DefinitionError
from turbines.structure.drive import Drive, smooth_ramp
from turbines.structure.mass import Lump, MassProperties, steiner


# ---------------------------------------------------------------------------- drive
def test_smooth_ramp_starts_and_ends_with_zero_acceleration():
    T = 4.0
    assert smooth_ramp(0.0, T) == 0.0 and smooth_ramp(T, T) == 1.0 and smooth_ramp(9.0, T) == 1.0
    assert smooth_ramp(T / 2, T) == pytest.approx(0.5)
    # x - sin(2 pi x) / (2 pi): d/dx = 1 - cos(2 pi x), zero at both ends
    h = 1e-5
    for t in (h, T - h):
        slope = (smooth_ramp(t + h / 2, T) - smooth_ramp(t - h / 2, T)) / h
        assert abs(slope) < 1e-6
    assert smooth_ramp(1.0, 0.0) == 1.0


def test_drive_speed_and_torque_law():
    d = Drive("free", speed_rpm=30.0, torque_nm=1e5, torque_k_nm_s2=2e4)
    assert d.speed(10.0) == pytest.approx(np.pi)
    assert d.resistant_torque(2.0) == pytest.approx(1e5 + 2e4 * 4.0)
    assert Drive(omega_rad_s=0.83).speed(7.0) == 0.83
    assert Drive().speed(7.926) == pytest.approx(7.926 * np.pi / 30)      # the definition's
    assert Drive("parked", speed_rpm=10.0).omega(10.0) == 0.0
    ramped = Drive("imposed", speed_rpm=10.0, ramp_s=5.0)
    assert ramped.initial_speed(10.0) == 0.0
    assert ramped.target_speed(2.5, 10.0) == pytest.approx(0.5 * np.pi / 3)
    with pytest.raises(DefinitionError, match="omega_rad_s"):
        Drive(speed_rpm=7.9, omega_rad_s=0.83)
    with pytest.raises(DefinitionError, match="mode"):
        Drive("spinning")


# ---------------------------------------------------------------------------- mass properties
def test_mass_properties_total_and_parallel_axis():
    a = MassProperties.point(2.0, [1.0, 0.0, 0.0])
    b = MassProperties.point(2.0, [-1.0, 0.0, 0.0])
    tot = a + b
    assert tot.mass == 4.0 and np.allclose(tot.cg, 0.0)
    # two point masses at +-1 m on x: Iyy = Izz = 2 m r^2 = 4, Ixx = 0
    assert np.allclose(tot.inertia, np.diag([0.0, 4.0, 4.0]))
    assert np.allclose(tot.inertia_about([0.0, 0.0, 1.0]), np.diag([4.0, 8.0, 4.0]))
    assert np.allclose(steiner(3.0, [0.0, 2.0, 0.0]), np.diag([12.0, 0.0, 12.0]))
    back = MassProperties.about_point(tot.mass, tot.cg, tot.inertia_about([1, 2, 3]), [1, 2, 3])
    assert np.allclose(back.inertia, tot.inertia)


def test_transformed_mass_keeps_the_invariants():
    rng = np.random.default_rng(1)
    A = rng.normal(size=(3, 3))
    J = A @ A.T
    m = MassProperties(5.0, [0.3, -0.2, 1.0], J)
    R, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    moved = m.transformed(R, [10.0, 0.0, 0.0])
    assert moved.mass == 5.0
    assert np.allclose(moved.cg, [10.0, 0.0, 0.0] + R @ m.cg)
    assert np.allclose(np.linalg.eigvalsh(moved.inertia), np.linalg.eigvalsh(J))


def test_lump_properties_against_the_hand_result():
    # node at z = 4 m, frame rotated 90 deg about z, mass centre 0.5 m along the local x
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    lump = Lump(10.0, np.array([0.5, 0.0, 0.0]), 1.0, 2.0, 3.0)
    p = lump.properties([0.0, 0.0, 4.0], R)
    assert np.allclose(p.cg, [0.0, 0.5, 4.0])
    J_ec = R @ np.diag([4.0, 5.0, 3.0]) @ R.T           # about the elastic centre
    assert np.allclose(p.inertia_about([0.0, 0.0, 4.0]), J_ec)


# ---------------------------------------------------------------------------- channels
def test_channel_set_matches_exact_names_then_the_longest_family():
    cs = ChannelSet([Channel("tipDeflection_*", "m", "tip"), Channel("tip*", "rad", "other"),
                     Channel("time", "s", "time")])
    assert cs.unit("tipDeflection_x_1") == "m" and cs.unit("tipTwist_1") == "rad"
    assert cs.unit("time") == "s"
    assert cs.units(["time", "mine"]) == {"time": "s", "mine": ""}
    with pytest.raises(KeyError):
        cs.spec("alpha_1")
    with pytest.raises(ValueError, match="twice"):
        ChannelSet([Channel("a", "m", ""), Channel("a", "m", "")])


def test_every_model_channel_is_declared(iwt):
    from turbines import load_turbine
    from turbines.structure.bodies import BodyOptions
    from turbines.structure.hawt import CHANNELS as HAWT
    from turbines.structure.hawt import TurbineModel, TurbineOptions
    from turbines.structure.vawt import CHANNELS as VAWT
    from turbines.structure.vawt import VawtModel, VawtOptions
    rigid = BodyOptions(model="rigid")
    hawt = TurbineModel(iwt, TurbineOptions(blade=rigid, tower=BodyOptions(model="cms"),
                                            section_stations=(10.0,)))
    assert [c for c in hawt.channels(0.0) if c not in HAWT] == []
    vawt = VawtModel(load_turbine("xrotor"), VawtOptions(blade=rigid))
    assert [c for c in vawt.channels(0.0) if c not in VAWT] == []


# ---------------------------------------------------------------------------- coupling timing
class _Probe(Coupling):
    def update(self, model, t_eval, lead):
        self.seen = (t_eval, lead)


class _Model:
    step_size = 0.04


def test_coupling_base_evaluates_at_mid_step():
    c = _Probe()
    c(_Model(), 1.04)                 # the update before the step from 1.00 to 1.04 s
    assert c.seen == pytest.approx((1.02, 0.02))
    c = _Probe(midstep=False)
    c(_Model(), 1.04)
    assert c.seen == pytest.approx((1.0, 0.0))


# ---------------------------------------------------------------------------- BEM kernel
def test_momentum_factors_against_the_hand_formulas():
    class Rotor:
        blades, tip_radius, hub_radius = 3, 60.0, 2.0
    phi, cl, cd, sigma, r = np.array([0.2]), np.array([0.4]), np.array([0.01]), 0.04, 40.0
    _, _, F, k, kp, a = momentum_factors(phi, cl, cd, sigma, r, Rotor, BEMOptions())
    cn = cl * np.cos(phi) + cd * np.sin(phi)
    ct = cl * np.sin(phi) - cd * np.cos(phi)
    F_hand = prandtl(3, r, 60.0, 2.0, np.sin(phi))
    assert F == pytest.approx(F_hand)
    assert k == pytest.approx(sigma * cn / (4 * F_hand * np.sin(phi) ** 2))
    assert kp == pytest.approx(sigma * ct / (4 * F_hand * np.sin(phi) * np.cos(phi)))
    assert a < 0.3 and a == pytest.approx(k / (1 + k))    # below Buhl's transition
    _, _, _, _, kp0, _ = momentum_factors(phi, cl, cd, sigma, r, Rotor,
                                          BEMOptions(wake_rotation=False))
    assert kp0 == 0.0


# ---------------------------------------------------------------------------- registries
def test_a_body_model_is_one_registry_entry(iwt):
    """A builder registered under a new name is accepted by the options, the run
    configuration and the builder dispatch, with no other change."""
    import exudyn as exu

    from loads.config import RunConfig
    from turbines.structure.bodies import BODY_MODELS, BodyOptions, RigidBody, add_blade
    BODY_MODELS.register("rigid-copy", BODY_MODELS.get("rigid"), "a second rigid model")
    try:
        opts = BodyOptions(model="rigid-copy")
        assert RunConfig.from_dict({"structure": {"blade": {"model": "rigid-copy"}}})
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        assert isinstance(add_blade(mbs, iwt.blade, opts), RigidBody)
    finally:
        BODY_MODELS.unregister("rigid-copy")
    with pytest.raises(DefinitionError, match="rigid-copy"):
        BodyOptions(model="rigid-copy")
