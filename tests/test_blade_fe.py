"""The project's beam FE against the independent Timoshenko reference and analytic solutions."""
import dataclasses

import numpy as np
import pytest
from reference_beam import ReferenceBeam, blade_axis, labelled

from turbines.definition import frames
from turbines.structure.beamfe import BeamFE, SectionTable, blade_fe, tower_fe
from turbines.structure.reduction import blade_families, number_labels


def uniform_table(L, ei_x=1.0, ei_y=1.0, m=1.0, ga=1e12, j=1e-6):
    one = np.ones(2)
    return SectionTable(arc=np.array([0.0, L]), ea=1e8 * one, ei_x=ei_x * one, ei_y=ei_y * one,
                        gj=1.0 * one, ga_x=ga * one, ga_y=ga * one, mass=m * one,
                        mass_offset=np.zeros((2, 3)), inertia_x=j * one, inertia_y=j * one)


def straight(n, L=1.0, table=None, point_masses=()):
    z = np.linspace(0, L, n + 1)
    return BeamFE(position=np.column_stack([0 * z, 0 * z, z]),
                  frame=np.repeat(np.eye(3)[None], n + 1, 0), arc=z,
                  sections=table or uniform_table(L), point_masses=list(point_masses))


def test_uniform_cantilever_analytic():
    # rotary inertia made negligible (it lowers mode 2 by ~ j/m beta^2, Rayleigh)
    f, _ = straight(20, table=uniform_table(1.0, j=1e-8)).modes(n=4)
    beta = np.array([1.875104, 4.694091])
    np.testing.assert_allclose(np.unique(np.round(f, 6))[:2], beta**2 / (2 * np.pi), rtol=1e-5)


def test_shear_rigid_sections_are_euler_bernoulli_whatever_the_shear_stiffness():
    """A soft shear stiffness (GA L^2 / EI = 20) lowers the first mode by about 1 %;
    shear_rigid leaves the flexibility out and gives the Euler-Bernoulli frequencies."""
    soft = uniform_table(1.0, ga=20.0, j=1e-8)
    f_t, _ = straight(20, table=soft).modes(n=4)
    f_eb, _ = straight(20, table=dataclasses.replace(soft, shear_rigid=True)).modes(n=4)
    beta = np.array([1.875104, 4.694091])
    np.testing.assert_allclose(np.unique(np.round(f_eb, 6))[:2], beta**2 / (2 * np.pi),
                               rtol=1e-5)
    assert f_t[0] < 0.995 * f_eb[0]


def test_timoshenko_shear_matches_closed_form_static_deflection():
    """Tip deflection of a cantilever with shear: P L^3 / 3EI + P L / kGA (exact)."""
    L, EI, GA, P = 2.0, 3.0, 50.0, 1.0
    fe = straight(4, L, uniform_table(L, ei_x=EI, ei_y=EI, ga=GA))
    free = fe.free_dofs((0,))
    F = np.zeros(fe.n_dof)
    F[6 * 4 + 1] = P
    u = np.zeros(fe.n_dof)
    u[free] = np.linalg.solve(fe.K[np.ix_(free, free)], F[free])
    assert u[6 * 4 + 1] == pytest.approx(P * L**3 / (3 * EI) + P * L / GA, rel=1e-10)


def test_tip_mass_cantilever_frequency_equation():
    """Uniform cantilever with a tip point mass: root of
    1 + cos b cosh b + r b (cos b sinh b - sin b cosh b) = 0, r = M_tip / (m L)."""
    from scipy.optimize import brentq
    r = 2.0
    def g(b):
        return (1 + np.cos(b) * np.cosh(b)
                + r * b * (np.cos(b) * np.sinh(b) - np.sin(b) * np.cosh(b)))
    b1 = brentq(g, 0.5, 1.8)
    fe = straight(20, point_masses=[(20, r * 1.0, np.zeros(3), np.zeros((3, 3)))])
    f, _ = fe.modes(n=1)
    assert f[0] == pytest.approx(b1**2 / (2 * np.pi), rel=1e-4)


@pytest.mark.parametrize("lam, flap", [(1.0, 3.6816), (2.0, 4.1373), (4.0, 5.5850)])
def test_rotating_uniform_beam_hodges(lam, flap):
    """Rotating uniform cantilever (no hub), flap and lead-lag frequencies (Hodges & Rutkowski,
    AIAA J. 19, 1981; lag^2 = flap^2 - Omega^2)."""
    fe = straight(20, table=uniform_table(1.0, ei_x=1.0, ei_y=1.0001))
    KG, S = fe.rotation_matrices([1, 0, 0], [0, 0, 0])
    f, _ = fe.modes(n=2, K_extra=lam**2 * (KG - S))
    w = np.sort(2 * np.pi * f)
    assert w[1] == pytest.approx(flap, rel=3e-4)                       # out of plane (along axis)
    assert w[0] == pytest.approx(np.sqrt(flap**2 - lam**2), rel=3e-4)  # in plane


def _reference(blade, omega=0.0, layout=None):
    ref = ReferenceBeam(blade_axis(blade, 400))
    axis, point = (1, 0, 0), (0, 0, 0)
    if layout is not None:
        r, o = frames.blade_root_in_shaft(0.0, layout.hub_radius_m, np.radians(layout.cone_deg))
        axis, point = r.T @ np.array([1.0, 0, 0]), r.T @ (-o)
    f, v = ref.frequencies(12, omega, axis, point)
    return labelled(f, v, ref)


def reference_frequencies(blade, n=8):
    """First n frequencies [Hz] of the clamped reference (in frequency order)."""
    return ReferenceBeam(blade_axis(blade, 400)).frequencies(n)[0]


@pytest.mark.parametrize("variant", [None, "reduced-stiffness"])
def test_iwt_blade_fe_against_reference(variant, request):
    """First 8 modes (they hold the first four bending modes and the first torsion-dominated
    mode of both blades) in frequency order."""
    blade = request.getfixturevalue("iwt" if variant is None else "iwt_reduced").blade
    f, _ = blade_fe(blade, 40).modes(n=8)
    np.testing.assert_allclose(f, reference_frequencies(blade), rtol=0.005)


def test_iwt_blade_fe_rotating_against_reference(iwt):
    omega = 10 * np.pi / 30
    ref = _reference(iwt.blade, omega, iwt.layout)
    fe = blade_fe(iwt.blade, 40)
    r, o = frames.blade_root_in_shaft(0.0, 2.0, np.radians(2.0))
    KG, S = fe.rotation_matrices(r.T @ np.array([1.0, 0, 0]), r.T @ (-o))
    f, phi = fe.modes(n=8, K_extra=omega**2 * (KG - S))
    ours = dict(zip(number_labels(blade_families(fe)(phi)), f))
    for name in ("flap 1", "edge 1", "flap 2"):
        assert ours[name] == pytest.approx(ref[name], rel=0.003), name
    assert ref["flap 1"] > 1.04 * _reference(iwt.blade)["flap 1"]      # Southwell stiffening


def test_tower_fe_steps_and_mass(iwt):
    fe = tower_fe(iwt.tower, 40)
    # total translational mass from a rigid-body mode: u_x = 1 everywhere
    ones = np.zeros(fe.n_dof)
    ones[0::6] = 1.0
    assert ones @ fe.M @ ones == pytest.approx(iwt.tower.mass_kg, rel=1e-3)
    # every table height (section steps included) is a node
    h = iwt.tower.sections["height_m"].to_numpy()
    assert np.all(np.min(np.abs(fe.arc[None, :] - h[:, None]), axis=1) < 1e-6)


def test_tower_side_side_stiffness_of_its_own(iwt):
    """ei_ss_nm2 = EI / 2: the first side-side mode of the bare Euler-Bernoulli tower falls by
    sqrt(2) (rotary inertia aside), the fore-aft one stays (the tower frame's x is downwind:
    bending about x is side-side). With shear flexibility the ratio is 0.3 % off sqrt(2)."""
    from turbines.definition.turbine import Tower
    sec = iwt.tower.sections.copy()
    sec["ei_ss_nm2"] = 0.5 * sec["ei_nm2"]
    soft = Tower(sec, iwt.tower.materials)
    f0, phi0 = tower_fe(iwt.tower, 40, shear_rigid=True).modes(n=4)
    f1, phi1 = tower_fe(soft, 40, shear_rigid=True).modes(n=4)

    def by_direction(f, phi):
        ux, uy = np.abs(phi[0::6]).sum(0), np.abs(phi[1::6]).sum(0)
        return f[ux > uy][0], f[uy > ux][0]          # (first fore-aft, first side-side)
    fa0, ss0 = by_direction(f0, phi0)
    fa1, ss1 = by_direction(f1, phi1)
    assert fa1 == pytest.approx(fa0, rel=1e-6)
    assert ss1 == pytest.approx(ss0 / np.sqrt(2), rel=5e-4)


def test_shear_centre_offset_twists_analytically():
    """Uniform cantilever, shear centre e ahead (+x) of the elastic centre, tip force F along
    y through the elastic centre: torque about the shear centre -e F, tip twist -e F L / GJ;
    the bending deflection is unchanged."""
    L, e, F, GJ = 3.0, 0.2, 5.0, 7.0
    tab = uniform_table(L, ei_x=50.0, ei_y=80.0, ga=1e9)
    tab = dataclasses.replace(tab, gj=GJ * np.ones(2), shear_offset=np.array([[e, 0, 0]] * 2))
    fe = straight(6, L, tab)
    free = fe.free_dofs((0,))
    Fv = np.zeros(fe.n_dof)
    Fv[6 * 6 + 1] = F
    u = np.zeros(fe.n_dof)
    u[free] = np.linalg.solve(fe.K[np.ix_(free, free)], Fv[free])
    assert u[6 * 6 + 5] == pytest.approx(-e * F * L / GJ, rel=1e-9)
    # the elastic centre also moves by e x twist
    assert u[6 * 6 + 1] == pytest.approx(F * L**3 / (3 * 50.0) + e * e * F * L / GJ, rel=1e-6)


def test_iwt_static_bend_twist_against_reference(iwt):
    """Tip flap force at the elastic axis: twist at 70 m of the project FE (flexibility element,
    torsion about the shear centre) against the reference (shear strain of the shear-centre
    line), two independent formulations of the same coupling. (The tip itself is ill-posed:
    GJ falls almost to zero over the last metre, so the tip twist depends on how an element
    integrates 1/GJ there.)"""
    blade = iwt.blade
    fe = blade_fe(blade, 60)
    force = 1e4 * fe.frame[-1][:, 1]                  # along y_ec at the tip (flapwise)
    i = int(np.argmin(np.abs(fe.arc - 70.0)))
    t = fe.frame[i][:, 2]
    Fv = np.zeros(fe.n_dof)
    Fv[-6:-3] = force
    free = fe.free_dofs((0,))
    u = np.zeros(fe.n_dof)
    u[free] = np.linalg.solve(fe.K[np.ix_(free, free)], Fv[free])
    import scipy.sparse.linalg as spla
    n = 1600
    ref = ReferenceBeam(blade_axis(blade, n))
    Fr = np.zeros(ref.ndof)
    Fr[6 * n:6 * n + 3] = force
    fr = np.arange(6, ref.ndof)
    ur = np.zeros(ref.ndof)
    ur[fr] = spla.spsolve(ref.K[fr][:, fr].tocsc(), Fr[fr])
    j = int(np.argmin(np.abs(np.linspace(0, blade.arc_length_m, n + 1) - fe.arc[i])))
    assert u[6 * i + 3:6 * i + 6] @ t == pytest.approx(ur[6 * j + 3:6 * j + 6] @ t, rel=0.02)
    y = fe.frame[-1][:, 1]
    assert u[-6:-3] @ y == pytest.approx(ur[6 * n:6 * n + 3] @ y, rel=0.01)


def _static_tip_load(fe, P):
    free = fe.free_dofs((0,))
    F = np.zeros(fe.n_dof)
    F[6 * (fe.n_nodes - 1) + 0] = P
    u = np.zeros(fe.n_dof)
    u[free] = np.linalg.solve(fe.K[np.ix_(free, free)], F[free])
    return u


def test_foreshortening_of_tip_loaded_cantilever_analytic():
    """Inextensible Euler-Bernoulli cantilever under a tip load: the tip moves inward by
    (1/2) int w'^2 ds = 0.6 delta^2 / L (delta the tip deflection)."""
    from turbines.structure.bodies import Foreshortening
    L = 2.0
    fe = straight(40, L, uniform_table(L, ei_x=3.0, ei_y=3.0))
    u = _static_tip_load(fe, 0.5)
    delta = u[6 * (fe.n_nodes - 1)]
    arcs = np.array([0.0, 0.5 * L, L])
    dp, dv = Foreshortening(fe, np.eye(fe.n_dof), arcs)(u, 0 * u)
    assert dp[-1, 2] == pytest.approx(-0.6 * delta**2 / L, rel=1e-3)
    assert dp[0] == pytest.approx(np.zeros(3), abs=1e-15)
    # half span: (P/2EI)^2 / 2 * int_0^{L/2} (2 L x - x^2)^2 dx, as a fraction of the tip value
    frac = (4 / 3 * 0.5**3 - 0.5**4 + 0.5**5 / 5) / (8 / 15)
    assert dp[1, 2] == pytest.approx(frac * dp[-1, 2], rel=2e-3)
    assert np.allclose(dv, 0.0)


def test_foreshortening_keeps_element_lengths_of_a_prebent_blade(iwt):
    """On the real (prebent, twisted) blade FE, arbitrary deflections: with the correction the
    element chords change length only by the linear axial strain, to third order."""
    from turbines.structure.bodies import Foreshortening
    fe = blade_fe(iwt.blade, n_elements=30)
    fs = Foreshortening(fe, np.eye(fe.n_dof), fe.arc)
    rng = np.random.default_rng(3)
    tip = _static_tip_load(fe, 1.0)
    shape = tip / np.abs(tip).max() + 1e-3 * rng.standard_normal(fe.n_dof)   # 1 m at the tip
    t = np.diff(fe.position, axis=0)
    L = np.linalg.norm(t, axis=1)
    t /= L[:, None]

    def length_error(scale, corrected):
        x = fe.position + scale * shape.reshape(-1, 6)[:, :3]
        if corrected:
            x = x + fs(scale * shape, 0 * shape)[0]
        chord = np.diff(x, axis=0)
        stretch = (np.diff(scale * shape.reshape(-1, 6)[:, :3], axis=0) * t).sum(1)
        return np.abs(np.linalg.norm(chord, axis=1) - (L + stretch)).max()
    e1, e2 = length_error(2.0, True), length_error(4.0, True)       # 2 and 4 m at the tip
    assert length_error(4.0, False) > 20 * e2          # the linear field stretches the chords
    assert e2 / e1 > 5.6        # what is left is third order or higher (x2 scale: x8 or more)


def test_foreshortening_velocity_is_the_time_derivative():
    from turbines.structure.bodies import Foreshortening
    fe = straight(10, 1.0)
    fs = Foreshortening(fe, np.eye(fe.n_dof), np.array([0.3, 1.0]))
    rng = np.random.default_rng(0)
    q, qd = 0.05 * rng.standard_normal(fe.n_dof), rng.standard_normal(fe.n_dof)
    eps = 1e-6
    fd = (fs(q + eps * qd, qd)[0] - fs(q - eps * qd, qd)[0]) / (2 * eps)
    np.testing.assert_allclose(fs(q, qd)[1], fd, rtol=1e-6, atol=1e-12)


def test_the_6x6_matrices_moved_to_the_elastic_centre_are_becas_own(iwt):
    """blade.matrices hold BECAS's stiffness at half chord in c2 axes; moved to the elastic
    centre and turned to the principal axes they must give what BECAS reports there (the
    structure table's EA, EI_flap, EI_edge) with no axial-bending or bending-bending coupling."""
    from turbines.structure.beamfe import blade_stiffness_matrices
    st = iwt.blade.structure
    K = blade_stiffness_matrices(iwt.blade, st["r_m"].to_numpy())
    np.testing.assert_allclose(K[:, 2, 2], st["ea_n"], rtol=1e-9)
    np.testing.assert_allclose(K[:, 3, 3], st["ei_flap_nm2"], rtol=1e-9)
    np.testing.assert_allclose(K[:, 4, 4], st["ei_edge_nm2"], rtol=1e-9)
    scale = np.sqrt(K[:, 2, 2] * K[:, 3, 3])
    assert np.abs(K[:, 2, 3] / scale).max() < 1e-9 and np.abs(K[:, 2, 4] / scale).max() < 1e-9
    assert np.abs(K[:, 3, 4] / K[:, 3, 3]).max() < 1e-9


def test_coupled_section_tip_moment_analytic():
    """A uniform cantilever whose 6x6 stiffness couples flap bending with torsion and
    extension: under a tip moment M_x the curvature and twist rate are C e_4 M_x everywhere
    (C the compliance), so the tip rotation is L C[3:6, 3] M_x and the tip stretch L C[2, 3] M_x."""
    L, Mx = 2.0, 1.0e3
    K = np.diag([1e7, 2e7, 5e7, 4e4, 9e4, 2e4]).astype(float)
    K[3, 5] = K[5, 3] = 1.2e4            # bend-twist
    K[2, 3] = K[3, 2] = 3.0e5            # extension-bend
    table = dataclasses.replace(uniform_table(L), stiffness=np.array([K, K]))
    fe = straight(8, L, table)
    free = fe.free_dofs((0,))
    f = np.zeros(fe.n_dof)
    f[-6 + 3] = Mx
    u = np.zeros(fe.n_dof)
    u[free] = np.linalg.solve(fe.K[np.ix_(free, free)], f[free])
    C = np.linalg.inv(K)
    np.testing.assert_allclose(u[-3:], L * C[3:6, 3] * Mx, rtol=1e-9)
    assert u[-4] == pytest.approx(L * C[2, 3] * Mx, rel=1e-9)


def test_section_matrices_barely_move_the_iwt_modes(iwt):
    """The IWT-7.5-164 blade's couplings are weak: the first modes within 0.1 %; beam and
    ancf bodies refuse the option."""
    from turbines.errors import DefinitionError
    from turbines.structure.bodies import BodyOptions
    from turbines.structure.modal import blade_modes
    base = {m.label: m.frequency_hz for m in blade_modes(iwt.blade, BodyOptions(model="cms"),
                                                         n_modes=6)}
    full = {m.label: m.frequency_hz for m in blade_modes(
        iwt.blade, BodyOptions(model="cms", section_matrices=True), n_modes=6)}
    for name in ("flap 1", "edge 1", "flap 2", "edge 2"):
        assert full[name] == pytest.approx(base[name], rel=1e-3), name
    with pytest.raises(DefinitionError, match="section_matrices"):
        BodyOptions(model="beam", section_matrices=True)
