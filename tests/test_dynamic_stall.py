"""Oye dynamic stall: static consistency, lag, hysteresis, and no change of the steady mean."""
import numpy as np
import pytest

from aero.bem import RotorGeometry
from aero.coupling import UnsteadyBEM
from aero.polars import StallTables
from loads.build import simulate
from loads.hawt import steady_wind
from turbines.structure.bodies import BodyOptions


@pytest.fixture(scope="module")
def rotor(iwt):
    return RotorGeometry.from_turbine(iwt)


def test_tables_reproduce_the_static_polar(rotor):
    st = StallTables(rotor.polars)
    a = np.radians(np.linspace(-180, 180, 721))[:, None] * np.ones(rotor.polars.n)
    f, inv, fs = st(a)
    cl, _, _ = rotor.polars(a)
    np.testing.assert_allclose(f * inv + (1 - f) * fs, cl, atol=1e-9)
    assert np.all((f >= 0) & (f <= 1))


def test_separation_lags_and_loops(rotor):
    """Pitching through stall at a station: the dynamic lift lags the static one (hysteresis
    loop with finite area), and a slow motion follows the static polar."""
    ds = UnsteadyBEM(rotor, dynamic_stall=True)
    j = 24                                             # outboard DU airfoil station
    W = 60.0
    alpha0 = np.radians(14.0)

    def run(freq, cycles=3, steps=400):
        ds.f_sep, ds._t_stall = None, None
        out = []
        T = 1.0 / freq
        for t in np.linspace(0, cycles * T, cycles * steps + 1):
            a = alpha0 + np.radians(6.0) * np.sin(2 * np.pi * freq * t)
            alpha = np.full((1, rotor.polars.n), a)
            cl_s, _, _ = rotor.polars(alpha)
            cl_d = ds._dynamic_lift(t, alpha, np.full_like(alpha, W), cl_s)
            if t >= (cycles - 1) * T:
                out.append((a, cl_s[0, j], cl_d[0, j]))
        return np.array(out)
    fast = run(freq=2.0)
    area = np.trapezoid(fast[:, 2], fast[:, 0])       # loop integral of cl d(alpha)
    assert abs(area) > 1e-3
    assert np.max(np.abs(fast[:, 2] - fast[:, 1])) > 0.05
    slow = run(freq=0.005, steps=2000)
    assert np.max(np.abs(slow[:, 2] - slow[:, 1])) < 0.01


def test_dynamic_stall_keeps_the_steady_mean():
    base = dict(wind_speed=11.0, blade=BodyOptions(model="rigid"), tower=None, gravity=False,
                inflow="quasi-steady", duration=8.0, output_dt=0.04)
    a = simulate(steady_wind(**base))
    b = simulate(steady_wind(**base, dynamic_stall=True))
    def last(df):
        return df.loc[df["time"] >= 2.0, "aeroPower"].mean()
    assert last(b) == pytest.approx(last(a), rel=0.005)


def test_stall_angles_of_a_capped_thin_airfoil_and_of_a_cylinder():
    """Lift 2 pi alpha capped at +-15 deg: stall angles +-15 deg; a cylinder (no lift) has none."""
    from aero.polars import GRID_DEG, PolarTable, StationPolars
    a = np.radians(GRID_DEG)
    cap = np.radians(15.0)
    cl = np.clip(2 * np.pi * a, -2 * np.pi * cap, 2 * np.pi * cap)
    wing = PolarTable(a, cl, np.full_like(a, 0.01), np.zeros_like(a), 18.0)
    cylinder = PolarTable(a, np.zeros_like(a), np.full_like(a, 0.5), np.zeros_like(a), 100.0)
    pos, neg = StationPolars.blend([wing, cylinder], [18.0, 100.0]).stall_angles()
    np.testing.assert_allclose(np.degrees([pos[0], neg[0]]), [15.0, -15.0], atol=0.25)
    assert np.isnan(pos[1]) and np.isnan(neg[1])


def test_stalled_share_and_the_coarse_step_warning():
    """Rigid IWT blades: at the 11 m/s operating point (fine pitch) almost nothing is beyond
    the static stall angles and no warning is given; at 20 m/s with the fine pitch (the
    deep-stall case of docs/aero-hawt.md) most of the blade is, and a 0.02 s step is flagged
    while 0.01 s is not."""
    def run(wind, h):
        return simulate(steady_wind(wind_speed=wind, pitch_deg=0.96,
                                              blade=BodyOptions(model="rigid"), tower=None,
                                              gravity=False, inflow="quasi-steady",
                                              duration=3.0, h=h, output_dt=0.1))
    normal, stalled, fine = run(11.0, 0.02), run(20.0, 0.02), run(20.0, 0.01)
    assert normal["stalledFraction"].max() < 0.05 and normal.attrs["warnings"] == []
    assert stalled["stalledFraction"].mean() > 0.3
    assert normal.attrs["units"]["stalledFraction"] == "-"
    assert len(stalled.attrs["warnings"]) == 1 and "h <= 0.01" in stalled.attrs["warnings"][0]
    assert fine.attrs["warnings"] == []
