"""The fast paths of the time step against the code they replace: the compiled BEM kernel
against the numpy equations, the blades' frame kinematics from one read of the coordinate
vectors against Exudyn's own node outputs, and the default time step by case kind."""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from aero import kernels
from aero.bem import BEMOptions, RotorGeometry
from aero.coupling import UnsteadyBEM
from loads.config import RunConfig, default_time_step, hawt_step_kind
from turbines.definition.frames import rot_x
from turbines.structure import load_sums


def _rotor_inputs(rotor, azimuth, rpm=10.0, wind=11.0):
    """Station positions, c2 frames and velocities of three rigid blades at ``azimuth`` [rad]
    (shaft along x, blades in the y-z plane, 4 deg of twist-like rotation), and the wind."""
    n = len(rotor.chord)
    arc = np.linspace(3.0, rotor.tip_radius - 0.5, n)
    pos, rot, vel = (np.zeros((3, n, 3)), np.zeros((3, n, 3, 3)), np.zeros((3, n, 3)))
    w = np.array([rpm * np.pi / 30, 0.0, 0.0])
    for b in range(3):
        R = rot_x(azimuth + 2 * np.pi * b / 3)
        pos[b] = (R @ np.array([[0.0, 0.0, s] for s in arc]).T).T + np.array([0.2, 0.0, 0.0])
        twist = np.radians(np.linspace(12.0, -2.0, n))
        for j in range(n):
            c, s = np.cos(twist[j]), np.sin(twist[j])
            # c2 frame: x_c along the chord (turned by the twist in the rotor plane), z_c span
            rot[b, j] = R @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ \
                np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]).T @ \
                np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
        vel[b] = np.cross(w, pos[b])
    wind_v = np.zeros((3, n, 3))
    wind_v[..., 0] = wind * (1 + 0.1 * np.sin(azimuth))     # changes from step to step
    return pos, rot, vel, wind_v


@pytest.mark.parametrize("inflow, options", [
    ("oye", BEMOptions()),
    ("quasi-steady", BEMOptions()),
    ("oye", BEMOptions(tip_loss=False, hub_loss=False, drag_in_induction=False)),
    ("oye", BEMOptions(wake_rotation=False, tangential_loss=False)),
])
def test_compiled_kernel_equals_the_numpy_code(iwt, inflow, options):
    """Twenty steps of the time-domain BEM through the compiled kernel and through the numpy
    code from the same inputs: forces, moments, induction states and the flow diagnostics
    agree to 1e-10 of their scale (skipped, with the reason, where numba is not installed)."""
    if not kernels.AVAILABLE:
        pytest.skip("numba (the 'fast' extra) is not installed")
    rotor = RotorGeometry.from_turbine(iwt)
    runs = {}
    for kernel in ("numpy", "numba"):
        bem = UnsteadyBEM(rotor, inflow, options, kernel=kernel)
        out = []
        for k in range(20):
            t = 0.04 * k
            pos, rot, vel, wind = _rotor_inputs(rotor, 1.047 * t)
            f, m = bem.loads(t, wind, pos, rot, vel, np.zeros(3), np.array([1.0, 0, 0]),
                             11.0)
            fl = bem.flow
            out.append((f, m, bem.W.copy(), bem.W_int.copy(), fl.alpha, fl.a, fl.Np, fl.phi))
        assert bem._use_kernel == (kernel == "numba")
        runs[kernel] = out
    for step_np, step_nb in zip(runs["numpy"], runs["numba"]):
        for a, b in zip(step_np, step_nb):
            assert np.abs(a - b).max() <= 1e-10 * max(np.abs(a).max(), 1.0)
    assert np.abs(runs["numpy"][-1][0]).max() > 1e3        # loaded: the check is not vacuous


def test_kernel_refuses_options_it_does_not_cover(iwt):
    rotor = RotorGeometry.from_turbine(iwt)
    bem = UnsteadyBEM(rotor, "oye", BEMOptions(high_induction="glauert"))
    assert not bem._use_kernel                        # runs the numpy code
    if kernels.AVAILABLE:
        with pytest.raises(ValueError, match="kernel='numba'"):
            _ = UnsteadyBEM(rotor, "oye", BEMOptions(skewed_wake=True), kernel="numba").\
                _use_kernel
    with pytest.raises(ValueError, match="kernel"):
        UnsteadyBEM(rotor, kernel="fortran")


def test_blade_frames_from_the_coordinate_vectors_equal_exudyns_outputs():
    """The cms blades' frame position, rotation, velocities and accelerations from one read of
    the system coordinates (Euler parameters, omega = G ep_t, alpha = G ep_tt) against
    Exudyn's node outputs of each blade, mid-run (turning, deformed, accelerating)."""
    from loads.build import build
    from loads.hawt import steady_wind
    model, coupling = build(steady_wind(wind_speed=11.0, duration=1.0, h=0.04))
    model.run(1.0, h=0.04, on_step=coupling)
    batch = model._batch
    fast = batch._stacked(model.mbs)
    slow = [b.kinematics(model.mbs) for b in batch.bodies]
    for i, name in enumerate(fast._fields):
        ref = np.array([k[i] for k in slow])
        assert np.abs(fast[i] - ref).max() <= 1e-10 * max(np.abs(ref).max(), 1e-3), name
    assert np.abs(fast.angular_velocity).max() > 1.0          # turning at 10 rpm


def test_default_step_by_case_kind(iwt):
    """0.04 s in attached flow; 0.02 s for stall (above rated at fine pitch), a pitch series,
    a parked rotor, beam blades and runs without aerodynamics (docs/aero-hawt.md)."""
    def kind(**d):
        return hawt_step_kind(RunConfig.from_dict({"aero": {"model": "bem"}, **d}), iwt)
    rated = iwt.operation.rated_wind_m_s
    assert kind() == "attached"
    assert kind(wind={"speed_m_s": rated + 5}, drive={"pitch_deg": 15.0}) == "attached"
    assert kind(wind={"speed_m_s": rated + 5}) == "fine"
    assert kind(wind={"kind": "step", "speed_m_s": 8.0, "step_time_s": 5.0,
                      "step_to_m_s": rated + 3}) == "fine"
    assert kind(drive={"mode": "parked"}) == "fine"
    assert kind(drive={"speed_rpm": 0.0}) == "fine"
    assert kind(structure={"blade": {"model": "beam"}}) == "fine"
    assert hawt_step_kind(RunConfig.from_dict({}), iwt) == "fine"          # no aerodynamics
    cfg = RunConfig.from_dict({"aero": {"model": "bem"}})
    assert default_time_step(cfg, "hawt", iwt) == 0.04


def test_compiled_station_kinematics_equal_the_numpy_code():
    """The blades' load-station positions, c2 frames, velocities and angular velocities, half
    a step ahead, through the compiled kernel and the numpy code (foreshortening on, the
    IWT's default), mid-run; and the loads applied after either give the same next step."""
    from turbines.structure.bodies import kernels as body_kernels
    if not body_kernels.AVAILABLE:
        pytest.skip("numba (the 'fast' extra) is not installed")
    from loads.build import build
    from loads.hawt import steady_wind
    model, coupling = build(steady_wind(wind_speed=11.0, duration=1.0, h=0.04))
    model.run(1.0, h=0.04, on_step=coupling)
    batch = model._batch
    assert batch._fs is not None
    out = {}
    for use in (False, True):
        batch.use_kernel = use
        out[use] = batch.states(model.mbs, lead=0.02), batch._cache[1], batch._cache[3]
    (st_np, A_np, arm_np), (st_k, A_k, arm_k) = out[False], out[True]
    for a, b in zip((*st_np, A_np, arm_np), (*st_k, A_k, arm_k)):
        assert np.abs(a - b).max() <= 1e-10 * max(np.abs(a).max(), 1.0)
    assert np.abs(st_np[2]).max() > 5.0                   # moving stations: not vacuous
    # the generalised forces of station loads: frame resultants and modal forces
    rng = np.random.default_rng(1)
    f, m = rng.normal(size=(2, *st_np[0].shape)) * 1e4
    applied = {}
    for use in (False, True):
        batch.use_kernel = use
        batch.apply_loads(model.mbs, f, m)
        applied[use] = [np.array(model.mbs.GetLoadParameter(ld, "loadVector"))
                        for b in batch.bodies for ld in b._frame_loads] + \
            [np.array(model.mbs.GetObjectParameter(b._modal_force, "forceVector"))
             for b in batch.bodies]
    for a, b in zip(applied[False], applied[True]):
        assert np.abs(a - b).max() <= 1e-10 * max(np.abs(a).max(), 1.0)
    # what the channels read: stations, lumped masses' positions and accelerations, roots
    kin = {}
    for use in (False, True):
        batch.use_kernel = use
        kin[use] = batch.channel_kinematics(model.mbs)
    for a, b in zip(kin[False], kin[True]):
        assert a.shape == b.shape
        assert np.abs(a - b).max() <= 1e-10 * max(np.abs(a).max(), 1.0)
    assert np.abs(kin[False][2]).max() > 5.0          # centripetal accelerations: not vacuous


@pytest.mark.parametrize("use_kernel", [False, True])
def test_batched_rigid_blades_equal_the_bodies_own_states(use_kernel):
    """Rigid blades stacked like cms blades without modes (RigidBladeSet): station states half
    a step ahead and the applied root force and moment equal each body's own (numpy and,
    where installed, the compiled kernel)."""
    from turbines.structure.bodies import kernels as body_kernels
    if use_kernel and not body_kernels.AVAILABLE:
        pytest.skip("numba (the 'fast' extra) is not installed")
    from loads.build import build
    from loads.hawt import steady_wind
    from turbines.structure.bodies import BodyOptions
    model, coupling = build(steady_wind(wind_speed=11.0, duration=1.0, h=0.04,
                                        blade=BodyOptions(model="rigid")))
    model.run(0.6, h=0.04, on_step=coupling)
    batch = model._state_set
    batch.use_kernel = use_kernel
    p, rot, v, w = batch.states(model.mbs, lead=0.02)
    for k, body in enumerate(batch.bodies):
        st = body.states(model.mbs, lead=0.02)
        for a, b in zip((st.position, st.rotation, st.velocity, st.angular_velocity),
                        (p[k], rot[k], v[k], w[k])):
            assert np.abs(a - b).max() <= 1e-10 * max(np.abs(a).max(), 1.0)
    f = np.random.default_rng(2).normal(size=p.shape) * 1e4
    batch.apply_loads(model.mbs, f, np.zeros_like(f))
    for k, body in enumerate(batch.bodies):
        total = [np.array(model.mbs.GetLoadParameter(ld, "loadVector")) for ld in body._loads]
        body.apply_loads(model.mbs, f[k], np.zeros_like(f[k]), lead=0.02)
        own = [np.array(model.mbs.GetLoadParameter(ld, "loadVector")) for ld in body._loads]
        for a, b in zip(own, total):
            assert np.abs(a - b).max() <= 1e-9 * max(np.abs(a).max(), 1.0)


def test_solver_statistics_and_options_reach_exudyn():
    """df.attrs['solver'] holds Exudyn's own counts (at least one Newton iteration per step,
    Jacobian updates fewer than iterations); a solver option changes them (full Newton: a
    Jacobian at every iteration); an unknown setting is an error naming it."""
    from loads.build import build
    from loads.hawt import steady_wind
    from turbines.structure.bodies import BodyOptions
    case = steady_wind(wind_speed=11.0, duration=0.4, h=0.04, blade=BodyOptions(model="rigid"),
                       tower=None)
    model, _ = build(case)
    st = model.run(0.4, h=0.04).attrs["solver"]
    assert st["steps"] == 10 and st["newton_iterations"] >= 10
    assert 1 <= st["jacobians"] < st["newton_iterations"]
    model, _ = build(case)
    model.solver_options = {"timeIntegration.newton.useModifiedNewton": False}
    full = model.run(0.4, h=0.04).attrs["solver"]
    assert full["jacobians"] == full["newton_iterations"]
    for bad in ("timeIntegration.newton.noSuchSetting", "timeIntegration.noSuchGroup.x"):
        model.solver_options = {bad: 1}
        with pytest.raises(ValueError, match=bad.replace(".", r"\.")):
            model.run(0.04, h=0.04)


def test_tower_top_pose_alone_equals_the_full_station_states():
    """The tower channels evaluate only the top station's pose (CmsBody.station_pose): equal
    to the last of the full station states, mid-run with the tower deflected."""
    from loads.build import build
    from loads.hawt import steady_wind
    model, coupling = build(steady_wind(wind_speed=11.0, duration=1.0, h=0.04))
    model.run(0.6, h=0.04, on_step=coupling)
    tb = model.tower.body
    kin = tb.kinematics(model.mbs)
    pos, rot = tb.station_pose(-1, kin)
    st = tb.states(model.mbs, kin=kin)
    assert np.abs(pos - st.position[-1]).max() <= 1e-12 * np.abs(st.position[-1]).max()
    assert np.abs(rot - st.rotation[-1]).max() <= 1e-12
    assert np.abs(st.position[-1] - model._top_reference).max() > 1e-3    # deflected
    # the lumped masses' and the top's accelerations, compiled and numpy
    from turbines.structure.bodies import kernels as body_kernels
    if not body_kernels.AVAILABLE:
        return
    got = {}
    for use in (False, True):
        tb.use_kernel = use
        got[use] = (*tb.mass_points(model.mbs, kin=kin)[2:], tb.accelerations(model.mbs, -1, kin))
    for a, b in zip(got[False], got[True]):
        assert np.abs(a - b).max() <= 1e-10 * max(np.abs(a).max(), 1.0)
    assert np.abs(got[False][1]).max() > 1e-3           # the tower moves: not vacuous


@pytest.mark.parametrize("kernel", [False, pytest.param(True, marks=pytest.mark.skipif(
    not load_sums.AVAILABLE, reason="numba is not installed"))])
def test_rigid_part_load_against_eulers_equations(kernel):
    """A rigid part turning about a tilted axis with an offset CG: the d'Alembert force is
    m (g - a_cg) with the centripetal and tangential accelerations written out, the moment
    about the node -(J w_dot + w x J w) in body axes (Euler's equations) plus the CG's arm."""
    rng = np.random.default_rng(7)
    A = Rotation.from_rotvec(rng.normal(size=3)).as_matrix()
    J = np.diag([4.0e5, 2.5e5, 1.2e5])                  # principal axes = node axes
    m, cg = 3.0e4, np.array([1.5, -0.4, 0.8])
    wb, alb = np.array([0.9, 0.0, 0.9]), np.array([0.05, -0.02, 0.1])   # body axes
    w, al = A @ wb, A @ alb
    p0, a0, g = np.array([2.0, 1.0, 100.0]), np.array([0.3, -0.1, 0.2]), np.array([0, 0, -9.81])
    f, mo = load_sums.rigid_load(A, w, al, a0, p0, m, cg, J, p0, g, kernel=kernel)
    arm = A @ cg
    a_cg = a0 + np.cross(al, arm) + np.cross(w, np.cross(w, arm))
    np.testing.assert_allclose(f, m * (g - a_cg), rtol=1e-13)
    euler = -(J @ alb + np.cross(wb, J @ wb))            # body axes
    np.testing.assert_allclose(mo, A @ euler + np.cross(arm, f), rtol=1e-12, atol=1e-9)


@pytest.mark.skipif(not load_sums.AVAILABLE, reason="numba is not installed")
def test_compiled_load_sums_equal_the_numpy_code():
    """Blade-root, lumped-mass and rigid-part force summation: the compiled loops against
    their numpy form on random states, to round-off; the root sum of lumps alone equals the
    lumped-mass sum (two codes, one quantity)."""
    rng = np.random.default_rng(3)
    B, k, n, ns = 3, 40, 25, 31
    pos, acc = rng.normal(size=(B, k, 3)) * 30, rng.normal(size=(B, k, 3)) * 5
    mass, g = rng.uniform(10, 900, k), np.array([0.0, 0.0, -9.81])
    f_ext, m_ext = rng.normal(size=(B, n, 3)) * 1e3, rng.normal(size=(B, n, 3)) * 1e2
    stations = rng.normal(size=(B, ns, 3)) * 30
    back = Rotation.from_rotvec([0.01, -0.02, 0.3]).as_matrix()
    ref = load_sums.blade_root_loads(pos, acc, mass, g, f_ext, m_ext, stations, back,
                                     kernel=False)
    got = load_sums.blade_root_loads(pos, acc, mass, g, f_ext, m_ext, stations, back,
                                     kernel=True)
    for a, b in zip(got, ref):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())
    zero = np.zeros((B, n, 3))
    F, M = load_sums.blade_root_loads(pos, acc, mass, g, zero, zero, stations, back)
    about = np.array([0.5, -1.0, 2.0])
    for kernel in (False, True):
        for b in range(B):
            Fl, Ml = load_sums.lumped_load(pos[b], acc[b], mass, g, about, kernel=kernel)
            np.testing.assert_allclose(Fl, F[b], rtol=1e-12)
            np.testing.assert_allclose(Ml, M[b] - np.cross(about, F[b]), rtol=1e-11,
                                       atol=1e-11 * np.abs(M[b]).max())
    A = Rotation.from_rotvec([0.3, 1.1, -0.4]).as_matrix()
    J = rng.normal(size=(3, 3)) * 1e4
    J = J @ J.T
    args = (A, rng.normal(size=3), rng.normal(size=3), rng.normal(size=3), rng.normal(size=3),
            2.5e5, rng.normal(size=3), J, rng.normal(size=3), g)
    for a, b in zip(load_sums.rigid_load(*args, kernel=True),
                    load_sums.rigid_load(*args, kernel=False)):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())
