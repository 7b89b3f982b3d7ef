"""Turbulent full-field inflow: frozen turbulence on a y-z grid, convected along +x at the mean
hub speed, read from TurbSim ``.bts`` files or HAWC2/Mann binary boxes, or generated with the
Mann model (hipersim, the optional ``turbulence`` extra) for an IEC 61400-1 turbine class.

Frame: the global report frame of :mod:`loads.wind` (x downwind, z up, y to the left seen from
upwind; heights z above the tower base, i.e. the ground), the frame TurbSim and hipersim use.
The grid plane stands at x = ``x_ref`` (the hub); a point at x sees the plane's time series
delayed by (x - x_ref) / U (Taylor's frozen turbulence).
"""
from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from turbines.errors import DefinitionError

from . import field_kernel

#: IEC 61400-1 ed. 4 turbine classes: reference wind speed V_ref [m/s] and turbulence
#: category reference intensity I_ref [-] (Table 1)
IEC_VREF = {"I": 50.0, "II": 42.5, "III": 37.5}
IEC_IREF = {"A+": 0.18, "A": 0.16, "B": 0.14, "C": 0.12}


def iec_class(name: str, field: str = "class") -> tuple[float, float]:
    """(V_ref [m/s], I_ref [-]) of a class such as 'IB', 'IIA+', 'IIIC' (DefinitionError
    naming ``field`` otherwise)."""
    s = str(name).strip().upper()
    for roman in ("III", "II", "I"):
        if s.startswith(roman) and s[len(roman):] in IEC_IREF:
            return IEC_VREF[roman], IEC_IREF[s[len(roman):]]
    raise DefinitionError("unknown IEC turbine class; give I, II or III with A+, A, B or C "
                          "(e.g. IB)", None, field, name)


def turbulence_sigma(v_hub: float, turbine_class: str, model: str = "NTM") -> float:
    """Standard deviation [m/s] of the longitudinal wind at hub height (IEC 61400-1 ed. 4,
    6.3.2.3 NTM: sigma_1 = I_ref (0.75 V_hub + 5.6); 6.3.3.3 ETM: sigma_1 = c I_ref
    (0.072 (V_ave / c + 3)(V_hub / c - 4) + 10), c = 2 m/s, V_ave = 0.2 V_ref)."""
    v_ref, i_ref = iec_class(turbine_class)
    if model == "NTM":
        return i_ref * (0.75 * v_hub + 5.6)
    if model == "ETM":
        c = 2.0
        return c * i_ref * (0.072 * (0.2 * v_ref / c + 3) * (v_hub / c - 4) + 10)
    raise DefinitionError("unknown turbulence model; NTM or ETM", None, "model", model)


def length_scale(hub_height: float) -> float:
    """The IEC longitudinal turbulence scale parameter Lambda_1 [m] (6.3.1): 0.7 z below 60 m,
    42 m above."""
    return 0.7 * hub_height if hub_height < 60.0 else 42.0


def kaimal_spectrum(f, sigma: float, v_hub: float, hub_height: float, component: int = 0):
    """One-sided IEC Kaimal spectrum S(f) [m^2/s] of component 0 (u), 1 (v) or 2 (w) at
    frequencies ``f`` [Hz] (Annex C: S f / sigma^2 = 4 f L / V / (1 + 6 f L / V)^(5/3), L =
    8.1, 2.7, 0.66 Lambda_1; sigma_v = 0.8 sigma_1, sigma_w = 0.5 sigma_1)."""
    L = (8.1, 2.7, 0.66)[component] * length_scale(hub_height)
    s = sigma * (1.0, 0.8, 0.5)[component]
    f = np.asarray(f, float)
    return 4 * s**2 * L / v_hub / (1 + 6 * f * L / v_hub) ** (5.0 / 3.0)


@dataclass(frozen=True, eq=False)
class FullField:
    """Wind on a y-z grid in time: ``velocity`` (nt, ny, nz, 3) [m/s] total (mean included),
    global axes; ``dt`` [s]; ``y`` (ny,) and ``z`` (nz,) ascending grid coordinates [m] (z
    above the ground); ``mean_speed`` [m/s] the convection speed; ``hub_height`` [m];
    ``periodic``: time wraps (else the ends are held); ``x_ref`` [m] the grid plane's x."""

    velocity: np.ndarray
    dt: float
    y: np.ndarray
    z: np.ndarray
    mean_speed: float
    hub_height: float
    periodic: bool = False
    x_ref: float = 0.0

    def __post_init__(self):
        for name in ("velocity", "y", "z"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), float))
        v = self.velocity
        if v.ndim != 4 or v.shape[1:] != (len(self.y), len(self.z), 3) or v.shape[0] < 2:
            raise ValueError(f"full field velocity must be (nt >= 2, {len(self.y)}, "
                             f"{len(self.z)}, 3), got {v.shape}")
        if not (self.dt > 0 and self.mean_speed > 0 and np.all(np.isfinite(v))):
            raise ValueError("full field: dt and mean speed must be > 0 and velocities finite")
        for name in ("y", "z"):
            a = getattr(self, name)
            if len(a) < 2 or np.any(np.diff(a) <= 0):
                raise ValueError(f"full field {name} must increase (at least two points)")

    @property
    def duration(self) -> float:
        """Length of the series [s]."""
        return (self.velocity.shape[0] - (0 if self.periodic else 1)) * self.dt

    def _is_uniform(self, grid: np.ndarray) -> bool:
        """The grid axis is evenly spaced (to 1e-9), evaluated once per axis."""
        uniform = self.__dict__.get("_uniform", {})
        if id(grid) not in uniform:
            d = (grid[-1] - grid[0]) / (len(grid) - 1)
            uniform[id(grid)] = bool(np.allclose(np.diff(grid), d, rtol=1e-9, atol=0.0))
            object.__setattr__(self, "_uniform", uniform)
        return uniform[id(grid)]

    def _axis(self, grid: np.ndarray, x: np.ndarray):
        """Cell index and weight along a grid axis (uniform grids by arithmetic)."""
        n = len(grid)
        d = (grid[-1] - grid[0]) / (n - 1)
        if self._is_uniform(grid):
            u = (x - grid[0]) / d
            i = np.clip(np.floor(u).astype(np.intp), 0, n - 2)
            return i, np.clip(u - i, 0.0, 1.0)
        i = np.clip(np.searchsorted(grid, x) - 1, 0, n - 2)
        return i, np.clip((x - grid[i]) / (grid[i + 1] - grid[i]), 0.0, 1.0)

    def at(self, position: np.ndarray, t: float, kernel: str = "auto") -> np.ndarray:
        """Velocity [m/s] at global positions (..., 3) [m] and time ``t`` [s]: linear in
        time, bilinear over the grid (points outside it take the edge's values). ``kernel``
        'auto' takes the compiled loop (:mod:`loads.field_kernel`) where numba is installed,
        'numpy' the numpy code: the eight neighbours of every point gathered in one indexing
        of the flattened field."""
        if kernel not in ("auto", "numpy"):
            raise ValueError(f"kernel: 'auto' or 'numpy' (got {kernel!r})")
        p = np.asarray(position, float)
        shape = p.shape[:-1]
        p = p.reshape(-1, 3)
        nt, ny, nz, _ = self.velocity.shape
        if kernel == "auto" and field_kernel.AVAILABLE:
            uniform = (self._is_uniform(self.y), self._is_uniform(self.z))
            out = field_kernel.gather(self._flat, (nt, ny, nz), self.y, self.z, uniform,
                                      self.periodic, self.dt, self.mean_speed, self.x_ref, t, p)
            return out.reshape(*shape, 3)
        s = (t - (p[:, 0] - self.x_ref) / self.mean_speed) / self.dt
        if self.periodic:
            s = np.mod(s, nt)
            i0 = np.floor(s).astype(np.intp) % nt
            i1, wt = (i0 + 1) % nt, s - np.floor(s)
        else:
            s = np.clip(s, 0.0, nt - 1.0)
            i0 = np.minimum(np.floor(s).astype(np.intp), nt - 2)
            i1, wt = i0 + 1, s - i0
        iy, wy = self._axis(self.y, p[:, 1])
        iz, wz = self._axis(self.z, p[:, 2])
        cell = iy * nz + iz                                   # (n,) lower corner in a plane
        corner = np.array([0, 1, nz, nz + 1])                 # +z, +y, +y+z
        idx = np.concatenate([(i0 * ny * nz + cell)[:, None] + corner,
                              (i1 * ny * nz + cell)[:, None] + corner], 1)     # (n, 8)
        wyz = np.stack([(1 - wy) * (1 - wz), (1 - wy) * wz, wy * (1 - wz), wy * wz], 1)
        w = np.concatenate([(1 - wt)[:, None] * wyz, wt[:, None] * wyz], 1)
        out = np.einsum("nk,nkc->nc", w, self._flat[idx])
        return out.reshape(*shape, 3)

    @property
    def _flat(self) -> np.ndarray:
        flat = self.__dict__.get("_flat_cache")
        if flat is None:
            flat = self.velocity.reshape(-1, 3)
            object.__setattr__(self, "_flat_cache", flat)
        return flat

    def hub_speed(self, t: float) -> float:
        """Longitudinal wind [m/s] at the hub point (x_ref, 0, hub height)."""
        last = self.__dict__.get("_hub_last")
        if last is not None and last[0] == t:        # the coupling, controller and channels
            return last[1]
        v = float(self.at(np.array([self.x_ref, 0.0, self.hub_height]), t)[0])
        object.__setattr__(self, "_hub_last", (t, v))
        return v


# ---------------------------------------------------------------------------- TurbSim .bts
_BTS_HEAD = struct.Struct("<h4i6f6fi")


def read_bts(path) -> FullField:
    """A TurbSim binary full-field file (format of TurbSim's user guide, 'AeroDyn full-field
    binary'): header int16 id (7 periodic, 8 not), int32 nz, ny, n_tower, nt, float32 dz, dy,
    dt, u_hub, z_hub, z_bottom, the slope and offset of u, v, w, int32 nchar and a text; then
    per time step the grid as int16 (component fastest, then y, then z) followed by the tower
    points; value = (int - offset) / slope. y runs from -(ny - 1) dy / 2."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise DefinitionError(f"cannot read: {exc.strerror}", str(path)) from None
    if len(raw) < _BTS_HEAD.size:
        raise DefinitionError("not a TurbSim .bts file (too short for the header)", str(path))
    (ident, nz, ny, ntwr, nt, dz, dy, dt, uhub, zhub, zbot, *scale, nchar) = \
        _BTS_HEAD.unpack_from(raw)
    body = _BTS_HEAD.size + nchar
    count = nt * 3 * (ny * nz + ntwr)
    if ident not in (7, 8) or min(nz, ny, nt) < 1 or ntwr < 0 or dt <= 0 \
            or len(raw) < body + 2 * count:
        raise DefinitionError(f"not a TurbSim .bts file or truncated (id {ident}, grid "
                              f"{ny} x {nz} x {nt}, {len(raw)} bytes)", str(path))
    data = np.frombuffer(raw, "<i2", count, body).reshape(nt, ny * nz + ntwr, 3)
    slope, offset = np.array(scale[0::2], np.float32), np.array(scale[1::2], np.float32)
    grid = (data[:, :ny * nz].astype(np.float32) - offset) / slope
    grid = grid.reshape(nt, nz, ny, 3).transpose(0, 2, 1, 3)      # (nt, ny, nz, 3)
    y = (np.arange(ny) - 0.5 * (ny - 1)) * dy
    z = zbot + np.arange(nz) * dz
    return FullField(np.ascontiguousarray(grid, np.float64), float(dt), y, z, float(uhub),
                     float(zhub), periodic=ident == 7)


def write_bts(path, field: FullField, text: str = "flexrotor full field") -> None:
    """Write ``field`` as a TurbSim .bts file (the layout :func:`read_bts` reads; no tower
    points; the grid's y must be centred). Written atomically."""
    v = field.velocity
    nt, ny, nz, _ = v.shape
    if not np.allclose(field.y, -field.y[::-1]):
        raise ValueError("a .bts grid is centred on y = 0")
    lo, hi = v.reshape(-1, 3).min(0), v.reshape(-1, 3).max(0)
    span = np.where(hi - lo > 0, hi - lo, 1.0)
    slope = (65535.0 / span).astype(np.float32)
    offset = (-32768.0 - slope * lo).astype(np.float32)
    ints = np.clip(np.round(v * slope + offset), -32768, 32767).astype("<i2")
    info = text.encode("ascii", "replace")
    head = _BTS_HEAD.pack(7 if field.periodic else 8, nz, ny, 0, nt, field.z[1] - field.z[0],
                          field.y[1] - field.y[0], field.dt, field.mean_speed,
                          field.hub_height, field.z[0], slope[0], offset[0], slope[1],
                          offset[1], slope[2], offset[2], len(info))
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(head + info + ints.transpose(0, 2, 1, 3).tobytes())
    tmp.replace(path)


# ---------------------------------------------------------------------------- Mann boxes
def read_mann(files, shape, spacing, mean_speed: float, hub_height: float,
              shear: float = 0.0) -> FullField:
    """A HAWC2/Mann binary box: three files of float32 fluctuations u, v, w, each (nx, ny, nz)
    with z fastest, spacing (dx, dy, dz) [m]; box x along the wind, its first plane reaching
    the rotor last (hipersim's and HAWC2's convention), y to the left, z up, centred on the
    hub. The mean wind ``mean_speed`` [m/s] with power-law ``shear`` is added to u; time step
    dx / U."""
    nx, ny, nz = (int(n) for n in shape)
    dx, dy, dz = (float(d) for d in spacing)
    comps = []
    for f in files:
        try:
            a = np.fromfile(f, "<f4")
        except OSError as exc:
            raise DefinitionError(f"cannot read: {exc.strerror}", str(f)) from None
        if a.size != nx * ny * nz:
            raise DefinitionError(f"a {nx} x {ny} x {nz} box needs {nx * ny * nz} float32 "
                                  f"values, the file has {a.size}", str(f))
        comps.append(a.reshape(nx, ny, nz)[::-1])        # time runs against box x
    y = (np.arange(ny) - 0.5 * (ny - 1)) * dy
    z = hub_height + (np.arange(nz) - 0.5 * (nz - 1)) * dz
    return with_mean(np.stack(comps, -1).astype(np.float64), dx / mean_speed, y, z,
                     mean_speed, hub_height, shear)


def with_mean(fluctuation, dt, y, z, mean_speed, hub_height, shear=0.0, periodic=False
              ) -> FullField:
    """A :class:`FullField` from fluctuations (nt, ny, nz, 3) plus the power-law mean wind
    [m/s] along +x (heights clipped at 1 m)."""
    v = np.array(fluctuation, float)
    profile = mean_speed * (np.maximum(z, 1.0) / hub_height) ** shear
    v[..., 0] += profile[None, None, :]
    return FullField(v, float(dt), np.asarray(y, float), np.asarray(z, float),
                     float(mean_speed), float(hub_height), periodic)


def generate_mann(mean_speed: float, hub_height: float, sigma: float, duration: float,
                  seed: int, width: float, n_grid: int = 33, dt: float | None = None,
                  shear: float = 0.0) -> FullField:
    """Mann turbulence (IEC 61400-1 Annex C: L = 0.8 Lambda_1, Gamma = 3.9) for ``duration``
    [s] at hub speed ``mean_speed`` [m/s], scaled so that u's standard deviation in time,
    averaged over the grid, is ``sigma`` [m/s] (v and w by the same factor, keeping the model's
    anisotropy), on an ``n_grid`` x ``n_grid`` square of side ``width`` [m] centred on the
    hub, generated by hipersim (FFT, the box doubled across the wind against periodicity);
    ``seed`` makes it reproducible; ``dt`` [s] the time step (default: the largest below 0.15 s
    that gives the box a power of two planes; the box's dx = U dt)."""
    try:
        from hipersim import MannTurbulenceField
    except ImportError:
        raise DefinitionError("turbulence generation needs the optional extra: pip install "
                              "'flexrotor[turbulence]' (hipersim)", None, "wind.turbulence",
                              "generate") from None
    length = duration * mean_speed
    nx = 1 << int(np.ceil(np.log2(length / (mean_speed * (dt or 0.15)))))
    dx = length / nx if dt is None else mean_speed * dt
    d = width / (n_grid - 1)
    box = MannTurbulenceField.generate(alphaepsilon=1.0, L=0.8 * length_scale(hub_height),
                                       Gamma=3.9, Nxyz=(nx, n_grid, n_grid), dxyz=(dx, d, d),
                                       seed=int(seed), HighFreqComp=0,
                                       double_xyz=(False, True, True))
    uvw = np.asarray(box.uvw[:], float)                  # (3, nx, ny, nz)
    # scaled so that u's variance in time, averaged over the grid, is sigma^2 (what the IEC
    # class asks for): hipersim's own scaling (scale_TI) integrates the model spectrum over
    # all wavenumbers, but a rotor-sized grid resolves only those below pi / dy across the
    # wind, and its points fall 10-15 % short of sigma (measured: docs/load-cases.md)
    uvw *= sigma / np.sqrt(uvw[0].var(axis=0).mean())      # per point over time, averaged
    y = (np.arange(n_grid) - 0.5 * (n_grid - 1)) * d
    z = hub_height + y
    return with_mean(np.moveaxis(uvw, 0, -1)[::-1], dx / mean_speed, y, z, mean_speed,
                     hub_height, shear, periodic=True)
