"""Turbulent inflow (loads.turbulence): a TurbSim .bts file built here from the format
specification read back exactly, the full field's interpolation and frozen convection against
fields whose values are known everywhere, generated Mann turbulence against the IEC class's
turbulence intensity and the Kaimal spectrum, and the input errors."""
import itertools
import struct

import numpy as np
import pytest

from loads import field_kernel
from loads.config import RunConfig, check_for_turbine
from loads.turbulence import (
    FullField,
    generate_mann,
    iec_class,
    kaimal_spectrum,
    read_bts,
    read_mann,
    turbulence_sigma,
    write_bts,
)
from loads.wind import WindField
from turbines import DefinitionError


def _bts_by_the_spec(path, grid, tower, dz, dy, dt, uhub, zhub, zbot, scale, periodic=False):
    """A .bts file written field by field as TurbSim's user guide lays it out (independent of
    write_bts): grid int16 (nt, nz, ny, 3) and tower int16 (nt, ntwr, 3)."""
    nt, nz, ny, _ = grid.shape
    ntwr = tower.shape[1]
    info = b"built in the test from the TurbSim format"
    with open(path, "wb") as f:
        f.write(struct.pack("<h", 7 if periodic else 8))
        f.write(struct.pack("<4i", nz, ny, ntwr, nt))
        f.write(struct.pack("<6f", dz, dy, dt, uhub, zhub, zbot))
        f.write(struct.pack("<6f", *scale))
        f.write(struct.pack("<i", len(info)))
        f.write(info)
        for it in range(nt):
            for iz in range(nz):
                for iy in range(ny):
                    f.write(struct.pack("<3h", *grid[it, iz, iy]))
            for k in range(ntwr):
                f.write(struct.pack("<3h", *tower[it, k]))


def test_a_bts_file_from_the_specification_reads_back_exactly(tmp_path):
    rng = np.random.default_rng(3)
    nt, nz, ny = 7, 4, 5
    grid = rng.integers(-32768, 32767, (nt, nz, ny, 3), dtype=np.int16)
    tower = rng.integers(-32768, 32767, (nt, 2, 3), dtype=np.int16)
    scale = (1200.0, -14000.0, 900.0, 10.0, 1500.0, 3.0)    # slope, offset of u, v, w
    _bts_by_the_spec(tmp_path / "a.bts", grid, tower, 8.0, 6.0, 0.05, 11.4, 90.0, 78.0, scale)
    f = read_bts(tmp_path / "a.bts")
    assert f.velocity.shape == (nt, ny, nz, 3)
    np.testing.assert_array_equal(f.z, 78.0 + 8.0 * np.arange(nz))
    np.testing.assert_array_equal(f.y, 6.0 * (np.arange(ny) - 2))
    assert f.dt == pytest.approx(0.05) and f.mean_speed == pytest.approx(11.4)
    assert f.hub_height == 90.0 and not f.periodic
    slope = np.float32(scale[0::2])
    offset = np.float32(scale[1::2])
    expected = (grid.astype(np.float32) - offset) / slope          # (nt, nz, ny, 3)
    np.testing.assert_array_equal(f.velocity, expected.transpose(0, 2, 1, 3))


def test_write_bts_round_trips_within_its_quantisation(tmp_path):
    rng = np.random.default_rng(4)
    v = rng.normal([10.0, 0.0, 0.0], [1.5, 1.0, 0.6], (50, 5, 3, 3))
    f = FullField(v, 0.1, np.linspace(-20, 20, 5), np.array([70.0, 90.0, 110.0]), 10.0, 90.0)
    write_bts(tmp_path / "b.bts", f)
    g = read_bts(tmp_path / "b.bts")
    span = v.reshape(-1, 3).max(0) - v.reshape(-1, 3).min(0)
    assert np.all(np.abs(g.velocity - v) <= span / 65535 * 0.51 + 1e-6 * span)
    np.testing.assert_allclose(g.y, f.y)
    np.testing.assert_allclose(g.z, f.z)


def _linear_field(periodic=False):
    """u = 10 + 0.01 y + 0.02 z + 0.5 t, v = 1 + t, w = -0.1 y: bilinear in space, linear in
    time, so the interpolation is exact inside the grid."""
    t = np.arange(0.0, 10.0 + 1e-9, 0.5)
    y = np.array([-30.0, -10.0, 5.0, 30.0])
    z = np.array([60.0, 90.0, 120.0])
    T, Y, Z = np.meshgrid(t, y, z, indexing="ij")
    v = np.stack([10 + 0.01 * Y + 0.02 * Z + 0.5 * T, 1 + T, -0.1 * Y], -1)
    return FullField(v, 0.5, y, z, 10.0, 90.0, periodic)


@pytest.mark.parametrize("kernel", ["auto", "numpy"])
def test_interpolation_is_exact_for_a_linear_field(kernel):
    f = _linear_field()
    p = np.array([[0.0, -22.0, 71.0], [0.0, 17.5, 113.0], [0.0, 0.0, 90.0]])
    t = 3.3
    got = f.at(p, t, kernel=kernel)
    y, z = p[:, 1], p[:, 2]
    np.testing.assert_allclose(got[:, 0], 10 + 0.01 * y + 0.02 * z + 0.5 * t, rtol=1e-12)
    np.testing.assert_allclose(got[:, 1], 1 + t, rtol=1e-12)
    np.testing.assert_allclose(got[:, 2], -0.1 * y, rtol=1e-12, atol=1e-12)
    # outside the grid: the edge's values
    assert f.at(np.array([0.0, 0.0, 500.0]), t)[0] == pytest.approx(f.at(np.array(
        [0.0, 0.0, 120.0]), t)[0])


@pytest.mark.skipif(not field_kernel.AVAILABLE, reason="numba (the 'fast' extra) is not "
                    "installed: the compiled field interpolation is not used")
@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("uniform", [True, False])
def test_the_compiled_field_interpolation_equals_the_numpy_code(periodic, uniform):
    rng = np.random.default_rng(11)
    y = np.linspace(-80.0, 80.0, 9) if uniform else np.array([-80, -50, -20, 0, 5, 30, 80.0])
    z = np.linspace(20.0, 180.0, 7) if uniform else np.array([20, 40, 100, 110, 180.0])
    v = rng.normal([11.0, 0.0, 0.0], [1.8, 1.4, 0.9], (40, len(y), len(z), 3))
    f = FullField(v, 0.25, y, z, 11.0, 119.0, periodic, x_ref=-3.0)
    # points inside, outside and on the grid lines, up- and downwind of the plane
    p = np.column_stack([rng.uniform(-30, 30, 300), rng.uniform(-100, 100, 300),
                         rng.uniform(0, 200, 300)])
    p[:20, 1], p[:20, 2] = y[rng.integers(0, len(y), 20)], z[rng.integers(0, len(z), 20)]
    for t in (0.0, 3.37, 9.75, 12.0, -1.0):         # the ends held or wrapped
        np.testing.assert_allclose(f.at(p, t), f.at(p, t, kernel="numpy"), rtol=1e-12,
                                   atol=1e-12)
    grid = p.reshape(10, 30, 3)
    assert f.at(grid, 2.0).shape == (10, 30, 3)
    with pytest.raises(ValueError, match="kernel"):
        f.at(p, 1.0, kernel="numba")


def test_frozen_turbulence_reaches_a_downwind_point_later():
    f = _linear_field()
    up, down = np.array([0.0, 3.0, 95.0]), np.array([20.0, 3.0, 95.0])     # 20 m = 2 s at U
    np.testing.assert_allclose(f.at(down, 5.0), f.at(up, 3.0), rtol=1e-12)


def test_a_periodic_field_wraps_and_the_wind_turns_it():
    rng = np.random.default_rng(5)
    v = rng.normal(size=(8, 2, 2, 3)) + np.array([12.0, 0.0, 0.0])
    f = FullField(v, 0.25, np.array([-50.0, 50.0]), np.array([40.0, 140.0]), 12.0, 90.0, True)
    p = np.array([0.0, 10.0, 80.0])
    np.testing.assert_allclose(f.at(p, 0.3), f.at(p, 0.3 + f.duration), rtol=1e-12)
    # a uniform field seen by a yawed rotor: the velocity turns with the direction
    u = FullField(np.tile([12.0, 0.0, 0.0], (4, 2, 2, 1)), 1.0, f.y, f.z, 12.0, 90.0)
    w = WindField(12.0, hub_height=90.0, direction=np.radians(20.0), field=u)
    np.testing.assert_allclose(w.velocity(np.array([[5.0, 2.0, 90.0]]), 1.0)[0],
                               12.0 * np.array([np.cos(np.radians(20)), np.sin(np.radians(20)),
                                                0.0]), rtol=1e-12)
    assert w.hub_speed(1.0) == pytest.approx(12.0)


def test_iec_classes_and_turbulence_standard_deviations():
    assert iec_class("IB") == (50.0, 0.14) and iec_class("iiia+") == (37.5, 0.18)
    # NTM sigma_1 = I_ref (0.75 V + 5.6); ETM with c = 2 m/s, V_ave = 0.2 V_ref
    assert turbulence_sigma(10.0, "IB") == pytest.approx(0.14 * (7.5 + 5.6))
    assert turbulence_sigma(10.0, "IB", "ETM") == pytest.approx(
        2 * 0.14 * (0.072 * (10.0 / 2 + 3) * (10.0 / 2 - 4) + 10))
    with pytest.raises(DefinitionError) as exc:
        iec_class("IVB", "wind.turbulence_class")
    assert exc.value.field == "wind.turbulence_class"


def test_kaimal_spectrum_integrates_to_the_variance():
    sigma, v = 1.8, 10.0
    f = np.logspace(-6, 4, 20001)
    for k, share in enumerate((1.0, 0.8, 0.5)):
        var = np.trapezoid(kaimal_spectrum(f, sigma, v, 120.0, k), f)
        assert var == pytest.approx((share * sigma) ** 2, rel=2e-3)


def test_mann_box_files_read_in_time_order(tmp_path):
    nx, ny, nz = 16, 3, 4
    rng = np.random.default_rng(6)
    comps = [rng.normal(size=(nx, ny, nz)).astype("<f4") for _ in range(3)]
    files = []
    for name, c in zip("uvw", comps):
        (tmp_path / f"{name}.bin").write_bytes(c.tobytes())
        files.append(tmp_path / f"{name}.bin")
    f = read_mann(files, (nx, ny, nz), (2.0, 10.0, 10.0), 8.0, 100.0)
    assert f.dt == pytest.approx(0.25)
    # the box's last plane reaches the rotor first; u carries the mean wind
    np.testing.assert_allclose(f.velocity[0, :, :, 0], comps[0][-1] + 8.0, rtol=1e-6)
    np.testing.assert_allclose(f.velocity[3, :, :, 2], comps[2][nx - 4], rtol=1e-6)
    np.testing.assert_allclose(f.z, 100.0 + 10.0 * (np.arange(nz) - 1.5))
    with pytest.raises(DefinitionError, match="float32 values"):
        read_mann(files, (nx, ny, nz + 1), (2.0, 10.0, 10.0), 8.0, 100.0)


def test_bad_bts_files_are_one_error_naming_the_file(tmp_path):
    (tmp_path / "short.bts").write_bytes(b"\x08\x00abc")
    with pytest.raises(DefinitionError, match=r"short\.bts"):
        read_bts(tmp_path / "short.bts")
    with pytest.raises(DefinitionError, match="cannot read"):
        read_bts(tmp_path / "missing.bts")
    f = _linear_field()
    write_bts(tmp_path / "cut.bts", FullField(f.velocity, f.dt, np.array([-30, -10, 10, 30.0]),
                                              f.z, 10.0, 90.0))
    data = (tmp_path / "cut.bts").read_bytes()
    (tmp_path / "cut.bts").write_bytes(data[:-10])
    with pytest.raises(DefinitionError, match="truncated"):
        read_bts(tmp_path / "cut.bts")


def test_generated_turbulence_needs_a_seed_and_a_hawt():
    cfg = RunConfig.from_dict({"wind": {"kind": "turbulent"}, "aero": {"model": "bem"}})
    with pytest.raises(DefinitionError) as exc:
        check_for_turbine(cfg, "hawt")
    assert exc.value.field == "seed"
    cfg = RunConfig.from_dict({"wind": {"kind": "turbulent"}, "seed": 1,
                               "aero": {"model": "tabulated"}})
    with pytest.raises(DefinitionError) as exc:
        check_for_turbine(cfg, "vawt")
    assert exc.value.field == "wind.kind"


hipersim = pytest.importorskip("hipersim", reason="the turbulence extra (hipersim) is not "
                               "installed: generated-turbulence checks skipped")


@pytest.fixture(scope="module")
def boxes():
    """Six 600 s seeds, class IB, 10 m/s at 120 m, the default 33 x 33 grid 160 m wide."""
    v, sigma = 10.0, turbulence_sigma(10.0, "IB")
    fields = [generate_mann(v, 120.0, sigma, 600.0, 1000 + s, 160.0) for s in range(6)]
    return v, sigma, fields


@pytest.mark.slow
def test_generated_turbulence_intensity_matches_the_class(boxes):
    v, sigma, fields = boxes
    hub = [f.velocity[:, 16, 16, 0] for f in fields]
    assert all(f.hub_speed(0.0) == pytest.approx(h[0]) for f, h in zip(fields, hub))
    ti = np.mean([h.std() for h in hub]) / v
    assert ti == pytest.approx(sigma / v, rel=0.05)
    # the hub mean over 600 s scatters by sigma (2 T_L / T)^0.5 = 0.6 m/s per seed
    assert np.mean([h.mean() for h in hub]) == pytest.approx(v, abs=0.5)
    # the IEC's lateral and vertical shares (0.8, 0.5) come from the Mann model itself
    sv = np.mean([f.velocity[:, 16, 16, 1].std() for f in fields]) / sigma
    sw = np.mean([f.velocity[:, 16, 16, 2].std() for f in fields]) / sigma
    assert sv == pytest.approx(0.8, abs=0.1) and sw == pytest.approx(0.5, abs=0.1)


@pytest.mark.slow
def test_generated_u_spectrum_follows_kaimal(boxes):
    """Averaged periodograms of the hub u in octave bands from 0.02 to 0.32 Hz against the
    IEC Kaimal spectrum: the Mann model with the IEC's parameters approximates it (within
    30 % per band; above 0.5 Hz the 5 m grid's missing cross-wind wavenumbers take energy,
    docs/load-cases.md)."""
    v, sigma, fields = boxes
    dt = fields[0].dt
    psd = []
    for f in fields:
        x = f.velocity[:, 16, 16, 0] - f.velocity[:, 16, 16, 0].mean()
        X = np.fft.rfft(x)
        psd.append(2 * dt / len(x) * np.abs(X) ** 2)
    freq = np.fft.rfftfreq(len(x), dt)
    S = np.mean(psd, 0)
    K = kaimal_spectrum(freq, sigma, v, 120.0)
    edges = 0.02 * 2.0 ** np.arange(0, 5)
    for lo, hi in itertools.pairwise(edges):
        b = (freq >= lo) & (freq < hi)
        assert S[b].mean() == pytest.approx(K[b].mean(), rel=0.30), (lo, hi)
