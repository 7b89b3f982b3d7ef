"""Unsteady section aerodynamics (aero/unsteady.py) against the linear theory written here from
first principles: Theodorsen's C(k) from Hankel functions, Wagner's function from its Fourier
integral, the apparent-mass closed forms of seed 004's equation 4, and a k-method flutter
solution; dynamic-stall loops of a NACA 0018 section against their expected behaviour."""
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq
from scipy.special import hankel2, sici

from aero.polars import PolarTable, ReynoldsPolars
from aero.unsteady import UnsteadySections, typical_section_flutter
from turbines import load_turbine


def exact_C(k):
    h1, h0 = hankel2(1, k), hankel2(0, k)
    return h1 / (h1 + 1j * h0)


def flat_plate(alpha, reynolds=None):
    return np.stack([2 * np.pi * alpha, 0 * alpha, 0 * alpha], -1)


def section_inputs(h_dot, alpha, alpha_dot, U, a):
    """Relative flow at the quarter chord, frames and angular velocity of a plate in a stream
    U along -X, plunging down at h_dot (elastic axis) and pitched nose-up alpha about the
    elastic axis a half chords aft of mid-chord (b = 1). Shapes (1, ...)."""
    x_c = np.array([np.cos(alpha), np.sin(alpha), 0.0])
    y_c = np.array([-np.sin(alpha), np.cos(alpha), 0.0])
    frames = np.stack([x_c, y_c, [0, 0, 1.0]], axis=1)[None]
    # quarter chord (a + 1/2) b ahead of the elastic axis
    v_qc = np.array([0.0, -h_dot, 0.0]) + (a + 0.5) * alpha_dot * y_c
    return (np.array([-U, 0.0, 0.0]) - v_qc)[None], frames, np.array([[0, 0, alpha_dot]])


def first_harmonic(t, x, w):
    """Complex amplitude of the e^{i w t} component of x over whole periods."""
    return 2 * np.mean(x * np.exp(-1j * w * t))


def drive(model, k, h_amp, a_amp, a=-0.5, U=1.0, steps=200, polars=flat_plate, rho=1.0):
    """Harmonic plunge h = h_amp sin(w t) and pitch alpha = a_amp sin(w t) at reduced
    frequency k = w b / U; returns the time, the recorded flows and the loads over the last
    whole period after the lag states settled."""
    w = k * U
    T = 2 * np.pi / w
    settle = max(2 * T, 400.0 / U)          # the slowest lag pole: ~31 half chords
    n_per = steps
    n_set = int(np.ceil(settle / T)) * n_per
    dt = T / n_per
    sec = UnsteadySections(model, np.array([2.0]), polars, air_density=rho)
    rec = []
    for i in range(n_set + n_per):
        t = i * dt
        s, c = np.sin(w * t), np.cos(w * t)
        f, m = sec.loads(t, *section_inputs(h_amp * w * c, a_amp * s, a_amp * w * c, U, a))
        if i >= n_set:
            rec.append((t, sec.flow, f[0], m[0]))
    return w, rec


@pytest.mark.parametrize("k", [0.01, 0.03, 0.1, 0.3, 1.0])
@pytest.mark.parametrize("motion", ["pitch", "plunge"])
def test_circulatory_lift_follows_theodorsen(k, motion):
    """The circulatory lift 2 pi alpha_E over the quasi-steady 2 pi alpha_34 is C(k): within
    2 % in magnitude and 2 deg in phase."""
    h_amp, a_amp = (0.0, 0.01) if motion == "pitch" else (0.01, 0.0)
    w, rec = drive("attached", k, h_amp, a_amp)
    t = np.array([r[0] for r in rec])
    ae = np.array([r[1].alpha_E[0] for r in rec])
    a34 = np.array([r[1].alpha_34[0] for r in rec])
    H = first_harmonic(t, ae, w) / first_harmonic(t, a34, w)
    C = exact_C(k)
    assert abs(abs(H) / abs(C) - 1) < 0.02
    assert abs(np.degrees(np.angle(H / C))) < 2.0
    # and the lift force itself: (l - l_am) = rho U^2 b 2 pi alpha_E, normal to the flow
    lift = np.array([r[2][1] for r in rec]) - np.array([r[1].lift_am[0] for r in rec]) * \
        np.cos(a_amp * np.sin(w * t))
    assert np.allclose(lift, 2 * np.pi * ae, atol=2e-3 * np.abs(2 * np.pi * ae).max())


@pytest.mark.parametrize("k", [0.03, 0.1, 0.3])
def test_plunge_thrust_is_garricks(k):
    """The chordwise (leading-edge suction) force of a plunging flat plate: Garrick's exact
    linear result, mean thrust coefficient pi |C(k)|^2 (k h0 / b)^2 (per q c). A VAWT blade's
    driving force is this suction in the oscillating cross-flow, so the lag lowers it."""
    h0 = 0.02
    _, rec = drive("attached", k, h0, 0.0)
    thrust = np.mean([r[2][0] for r in rec]) / (0.5 * 1.0 * 1.0**2 * 2.0)   # q c, U = b = 1
    assert thrust == pytest.approx(np.pi * abs(exact_C(k))**2 * (k * h0)**2, rel=0.03)


def wagner_exact(s, K=200.0):
    """phi(s) = 1 + (2/pi) int_0^inf (F(k) - 1) / k sin(k s) dk, F = Re C(k); beyond K the
    integrand is -sin(k s) / (2 k) (F -> 1/2, within 1e-6 at K = 200): its integral is
    -(pi/2 - Si(K s)) / 2."""
    def integrand(k):
        return (exact_C(k).real - 1) / k if k > 0 else 0.0
    val = quad(integrand, 0, K, weight="sin", wvar=s, limit=800)[0]
    tail = -0.5 * (np.pi / 2 - sici(K * s)[0])
    return 1 + 2 / np.pi * (val + tail)


def test_wagner_fit_and_step_response():
    assert wagner_exact(1e-3) == pytest.approx(0.5, abs=2e-3)       # the integral is right
    # the asymptote 1 - 1/s (F(k) - 1 ~ -pi k / 2 for small k)
    assert 1 - wagner_exact(1000.0) == pytest.approx(1 / 1000.0, rel=0.05)
    U, dt = 1.0, 0.01
    sec = UnsteadySections("attached", np.array([2.0]), flat_plate)
    step = 0.01
    out = {}
    for i in range(6001):
        t = i * dt
        alpha = 0.0 if i == 0 else step
        sec.loads(t, *section_inputs(0.0, alpha, 0.0, U, -0.5))
        out[round(t, 6)] = sec.flow.alpha_E[0] / step
    for s in (0.5, 1, 2, 5, 10, 20, 40, 60):
        assert out[float(s)] == pytest.approx(wagner_exact(s), abs=0.006), s


@pytest.mark.parametrize("a", [-0.5, 0.0, 0.3])
def test_apparent_mass_equals_the_closed_forms(a):
    """l1 = rho pi b^2 (h'' + U alpha' - a b alpha'') and the moment about the elastic axis
    m1 = rho pi b^3 (a h'' - U (1/2 - a) alpha' - b (1/8 + a^2) alpha'') (seed 004, eq. 4)."""
    U, rho, k = 1.0, 1.0, 0.5
    w = k * U
    h0, a0 = 0.02, 0.01
    sec = UnsteadySections("attached", np.array([2.0]), flat_plate, air_density=rho)
    T = 2 * np.pi / w
    dt = T / 2000
    l_num, m_num, l_ref, m_ref = [], [], [], []
    for i in range(2001):
        t = i * dt
        s, c = np.sin(w * t), np.cos(w * t)
        h_d, al, al_d = h0 * w * c, a0 * s, a0 * w * c
        sec.loads(t, *section_inputs(h_d, al, al_d, U, a))
        if i < 2:
            continue
        # analytic rates at the midpoint of the backward difference
        tm = t - 0.5 * dt
        h_dd, al_dm, al_dd = -h0 * w**2 * np.sin(w * tm), a0 * w * np.cos(w * tm), \
            -a0 * w**2 * np.sin(w * tm)
        l1 = rho * np.pi * (h_dd + U * al_dm - a * al_dd)
        m1 = rho * np.pi * (a * h_dd - U * (0.5 - a) * al_dm - (1 / 8 + a * a) * al_dd)
        fl = sec.flow
        # module: lift_am at mid-chord (a b ahead of the elastic axis), couple about mid-chord
        l_num.append(fl.lift_am[0])
        m_num.append(fl.moment_am[0] + a * fl.lift_am[0])
        l_ref.append(l1)
        m_ref.append(m1)
    scale_l, scale_m = np.abs(l_ref).max(), np.abs(m_ref).max()
    # second-order small terms (amplitude^2) and the midpoint rule leave < 1 %
    assert np.abs(np.subtract(l_num, l_ref)).max() < 0.01 * scale_l
    assert np.abs(np.subtract(m_num, m_ref)).max() < 0.01 * scale_m


def kmethod_flutter(mu, a, xa, r2, sigma):
    """Theodorsen's flutter determinant solved by the k (V-g) method: b = 1, w_a = 1, m = 1."""
    Mm = np.array([[1.0, xa], [xa, r2]])
    Kb = np.diag([sigma**2, r2])

    def Z_of(k):
        C, p = exact_C(k), 1 / mu                 # pi rho b^2 / m
        Lh = p * (-1 + 2j * C / k)
        La = p * (1j / k + a + 2 * C * (1 / k**2 + (0.5 - a) * 1j / k))
        Mh = p * (-a + 2j * (a + 0.5) * C / k)
        Ma = p * (-(0.5 - a) * 1j / k + (1 / 8 + a * a)
                  + 2 * (a + 0.5) * C * (1 / k**2 + (0.5 - a) * 1j / k))
        A = -Mm + np.array([[Lh, La], [-Mh, -Ma]])
        return np.linalg.eigvals(np.linalg.solve(Kb, -A))     # Z = (1 + i g) (w_a / w)^2
    ks = np.logspace(-2, 1, 600)[::-1]                       # from high k (low speed) down
    Z = [Z_of(k) for k in ks]
    for i in range(1, len(ks)):
        for z0 in Z[i - 1]:
            z1 = Z[i][np.argmin(np.abs(Z[i] - z0))]
            if z0.imag < 0 <= z1.imag or z0.imag > 0 >= z1.imag:
                def g(k, ref=z0):
                    zz = Z_of(k)
                    return zz[np.argmin(np.abs(zz - ref))].imag
                kf = brentq(g, ks[i], ks[i - 1], xtol=1e-12)
                zz = Z_of(kf)
                w = 1 / np.sqrt(zz[np.argmin(np.abs(zz.imag))].real)
                return w / kf, w
    raise AssertionError("no flutter crossing")


@pytest.mark.slow
@pytest.mark.parametrize("params", [(20.0, -0.4, 0.2, 0.25, 0.4), (10.0, -0.2, 0.1, 0.3, 0.5)])
def test_typical_section_flutter_matches_the_k_method(params):
    u_ref, w_ref = kmethod_flutter(*params)
    u_f, w_f = typical_section_flutter(*params, speed_range=(0.5, 0.5 + 2 * u_ref))
    assert u_f == pytest.approx(u_ref, rel=0.02)
    assert w_f == pytest.approx(w_ref, rel=0.02)


# ---------------------------------------------------------------------- dynamic stall
def naca0018():
    g = load_turbine("xrotor").groups[0]
    return ReynoldsPolars([PolarTable.from_definition(p) for p in g.polars])


def pitching_loop(mean_deg, amp_deg, k, periods=4, steps=400, model="dynamic-stall"):
    pol = naca0018()
    U, c = 40.0, 1.0
    re = np.array([U * c / 1.5e-5])
    w = 2 * k * U / c
    T = 2 * np.pi / w
    dt = T / steps
    sec = UnsteadySections(model, np.array([c]), pol.with_stall().rows, apparent_mass=False)
    cl, al = [], []
    for i in range(periods * steps + 1):
        t = i * dt
        alpha = np.radians(mean_deg + amp_deg * np.sin(w * t))
        sec.loads(t, *section_inputs(0.0, alpha, 0.0, U, -0.5), reynolds=re)   # no pitch rate
        cl.append(sec.flow.cl[0])
        al.append(alpha)
    return np.array(al), np.array(cl), pol, re


def test_dynamic_stall_loops_close_and_overshoot_static_stall():
    al, cl, pol, re = pitching_loop(12.0, 10.0, k=0.08)
    n = 400
    last, before = cl[-n - 1:], cl[-2 * n - 1:-n]
    assert np.abs(last - before).max() < 0.01 * np.abs(last).max()       # periodic: closes
    assert abs(last[0] - last[-1]) < 0.01
    static = pol(np.radians(np.linspace(-30, 30, 601)), re[0])[0]
    # delayed separation lifts the loop above static stall; hysteresis: up and down differ
    assert last.max() > 1.1 * static.max()
    rising, falling = last[0:n // 4 + 1], last[n // 2:n // 4 - 1:-1]   # same angles
    assert np.allclose(al[-n - 1:][0:n // 4 + 1], al[-n - 1:][n // 2:n // 4 - 1:-1])
    assert np.abs(rising - falling).max() > 0.1


def test_dynamic_stall_reduces_to_the_static_polar_for_slow_motion():
    al, cl, pol, re = pitching_loop(10.0, 15.0, k=0.0005, periods=1, steps=2000)
    static = pol(al, re[0])[0]
    assert np.abs(cl - static)[200:].max() < 0.03


def test_dynamic_stall_bounded_through_reversed_flow():
    """A section swinging through 180 deg (the trailing edge ahead) stays bounded by the
    static polar's extremes, without jumps at the wrap of the angle."""
    _, cl, pol, re = pitching_loop(180.0, 40.0, k=0.05)
    grid = pol(np.radians(np.linspace(-180, 180, 1441)), re[0])[0]
    assert np.all(np.isfinite(cl))
    assert cl.max() <= grid.max() + 0.05 and cl.min() >= grid.min() - 0.05
    assert np.abs(np.diff(cl)).max() < 0.1


def test_attached_model_steady_equals_the_static_polar():
    """In a steady flow without rotation the unsteady model is the quasi-steady one."""
    pol = naca0018()
    re = np.full(5, 2e6)
    sec = UnsteadySections("dynamic-stall", np.full(5, 1.0), pol.with_stall().rows)
    alpha = np.radians([-8.0, 0.0, 5.0, 14.0, 60.0])
    u = np.stack([-30 * np.cos(alpha), 30 * np.sin(alpha), 0 * alpha], -1)
    frames = np.broadcast_to(np.eye(3), (5, 3, 3))
    for t in (0.0, 0.1, 0.2):
        f, m = sec.loads(t, u, frames, np.zeros((5, 3)), re)
    cl, cd, cm = pol(alpha, re)
    assert np.allclose(sec.flow.cl, cl, atol=1e-9) and np.allclose(sec.flow.cd, cd, atol=1e-9)
    q = 0.5 * 1.225 * 30**2
    e_d = u / 30.0
    e_l = np.cross(e_d, [0, 0, 1.0])
    assert np.allclose(f, q * (cl[:, None] * e_l + cd[:, None] * e_d), rtol=1e-9)
    assert np.allclose(m[:, 2], q * cm, rtol=1e-9)


def test_dms_with_unsteady_sections_tends_to_quasi_steady_for_small_chords():
    """The unsteady model's lag scales with the reduced frequency k = c / (2 r): on the SNL 17 m
    rotor with the chord shrunk 20-fold the unsteady streamtube torque is the quasi-steady one
    within 1 %. At the real chord the driving force, the leading-edge suction of the 1P
    cross-flow, scales like Garrick's abs(C(k))^2 (test_plunge_thrust_is_garricks): the ratio
    is at most the equator's factor (the smallest k of the blade) and within 0.08 of it."""
    import dataclasses

    from aero.vawt import dms, dms_unsteady, rotors_from_definition
    d = load_turbine("snl-17m")
    rot = rotors_from_definition(d, 20)[0]
    om = d.rotor_speed_rpm * np.pi / 30
    V = om * d.max_radius_m / 5.0
    small = dataclasses.replace(rot, chord=rot.chord * 0.05)
    qs = dms(small, V, om).torque
    un = dms_unsteady(small, V, om, "attached", revolutions=3)["torque"]
    assert un == pytest.approx(qs, rel=0.01)
    full_qs = dms(rot, V, om).torque
    full = dms_unsteady(rot, V, om, "attached", revolutions=3, steps_per_revolution=180)
    garrick = abs(exact_C(rot.chord.mean() / (2 * rot.radius.max())))**2      # 0.883
    assert garrick - 0.08 < full["torque"] / full_qs < garrick + 0.01


def test_indicial_fits_against_the_exact_theodorsen_function():
    """The documented accuracy of the fits (docs/unsteady.md): WAGNER_FIT within 0.8 % and
    0.6 deg of C(k) for k = 0.01..1, R. T. Jones' classical fit 2.08 % out (why it was not
    kept)."""
    from aero.unsteady import JONES_FIT, WAGNER_FIT, fit_transfer
    k = np.logspace(-2, 0, 300)
    C = exact_C(k)
    for fit, mag, phase in ((WAGNER_FIT, 0.008, 0.6), (JONES_FIT, 0.021, 1.4)):
        H = fit_transfer(k, fit)
        assert np.abs(np.abs(H) / np.abs(C) - 1).max() < mag
        assert np.abs(np.degrees(np.angle(H / C))).max() < phase
    assert np.abs(np.abs(fit_transfer(k, JONES_FIT)) / np.abs(C) - 1).max() > 0.02
    assert sum(WAGNER_FIT.A) == pytest.approx(0.5, abs=1e-12)        # phi(0) = 1/2
