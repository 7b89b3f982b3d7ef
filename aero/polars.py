"""Airfoil polars: per-station tables, fast vectorised lookup, readers, Viterna extrapolation.

Angles in radians inside the numerics (files and definitions use degrees). Coefficients: lift
``cl``, drag ``cd``, pitching moment ``cm`` about the quarter chord, nose up positive.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

GRID_DEG = np.linspace(-180.0, 180.0, 1441)         # 0.25 deg: the common lookup grid


class PolarError(ValueError):
    """A polar file or table is malformed (names file, field and value)."""


@dataclass(frozen=True)
class PolarTable:
    """One airfoil table: ``alpha`` [rad] increasing, ``cl``, ``cd``, ``cm``, optional
    relative thickness [%] and Reynolds number."""

    alpha: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    rel_thickness_pct: float = 0.0
    reynolds: float = 0.0
    name: str = ""

    def __post_init__(self):
        a = np.asarray(self.alpha, float)
        for key in ("cl", "cd", "cm"):
            v = np.asarray(getattr(self, key), float)
            if v.shape != a.shape:
                raise PolarError(f"{self.name or 'polar'}: column {key} has {v.size} values for "
                                 f"{a.size} angles")
            if not np.all(np.isfinite(v)):
                raise PolarError(f"{self.name or 'polar'}: column {key} holds NaN or inf")
        if np.any(np.diff(a) <= 0):
            raise PolarError(f"{self.name or 'polar'}: alpha must increase")

    @classmethod
    def from_definition(cls, polar) -> PolarTable:
        t = polar.table
        return cls(np.radians(t["alpha_deg"].to_numpy()), t["cl"].to_numpy(),
                   t["cd"].to_numpy(), t["cm"].to_numpy(), polar.rel_thickness_pct,
                   polar.reynolds, polar.name)

    def spans_full_circle(self) -> bool:
        return self.alpha[0] <= -np.pi + 1e-6 and self.alpha[-1] >= np.pi - 1e-6

    def on_grid(self) -> np.ndarray:
        """(3, n_grid) cl, cd, cm on :data:`GRID_DEG` (periodic in alpha)."""
        if not self.spans_full_circle():
            raise PolarError(f"{self.name or 'polar'}: spans {np.degrees(self.alpha[0]):.1f}.."
                             f"{np.degrees(self.alpha[-1]):.1f} deg; extrapolate it first "
                             "(viterna)")
        g = np.radians(GRID_DEG)
        return np.array([np.interp(g, self.alpha, getattr(self, k)) for k in ("cl", "cd", "cm")])


def viterna(table: PolarTable, cd_max: float | None = None, aspect_ratio: float = 10.0,
            n: int = 361) -> PolarTable:
    """Extend a table that stops short of +-180 deg (Viterna & Corrigan 1982).

    Beyond the last measured angle (stall) the coefficients follow
    ``cl = A1 sin 2a + A2 cos^2 a / sin a``, ``cd = B1 sin^2 a + B2 cos a``, with
    ``cd_max = 1.11 + 0.018 AR`` by default; the negative side and the reversed-flow quadrants
    mirror it (cl antisymmetric about 90 deg, scaled by 0.7 in reverse flow as usual); cm is
    held at its end values and falls to the flat-plate -0.5 sin(a) slope past 90 deg.
    """
    if table.spans_full_circle():
        return table
    a, cl, cd = table.alpha, table.cl, table.cd
    cdmax = cd_max if cd_max is not None else 1.11 + 0.018 * aspect_ratio
    a_s, cl_s, cd_s = a[-1], cl[-1], cd[-1]
    B1 = cdmax
    A1 = B1 / 2.0
    B2 = (cd_s - B1 * np.sin(a_s) ** 2) / np.cos(a_s)
    A2 = (cl_s - B1 * np.sin(a_s) * np.cos(a_s)) * np.sin(a_s) / np.cos(a_s) ** 2

    def upper(x):            # a_s < x <= 90 deg
        return (A1 * np.sin(2 * x) + A2 * np.cos(x) ** 2 / np.sin(x),
                B1 * np.sin(x) ** 2 + B2 * np.cos(x))
    grid = np.linspace(-np.pi, np.pi, n)
    out_cl, out_cd, out_cm = np.empty(n), np.empty(n), np.empty(n)
    for i, x in enumerate(grid):
        if a[0] <= x <= a[-1]:
            out_cl[i], out_cd[i] = np.interp(x, a, cl), np.interp(x, a, cd)
            out_cm[i] = np.interp(x, a, table.cm)
            continue
        y = abs(x)
        if y <= np.pi / 2:
            c, d = upper(max(y, a_s))
            scale = 1.0
        else:            # reversed flow: mirror about 90 deg, 0.7 on lift
            c, d = upper(max(np.pi - y, a_s))
            c, scale = -c, 0.7
        sign = 1.0 if x > 0 else -1.0
        out_cl[i] = sign * scale * c
        out_cd[i] = d
        out_cm[i] = -0.5 * np.sin(x) * (abs(x) > np.pi / 2) + \
            (table.cm[-1] if x > 0 else table.cm[0]) * (abs(x) <= np.pi / 2)
    return PolarTable(grid, out_cl, np.maximum(out_cd, 0.0), out_cm, table.rel_thickness_pct,
                      table.reynolds, table.name)


class StationPolars:
    """Polars of n blade stations on a common grid, looked up vectorised.

    ``StationPolars.blend(tables, thickness)`` interpolates, for every station, between the two
    tables of neighbouring relative thickness (the IWT-7.5-164 convention; outside the range the
    nearest table). With several Reynolds numbers per airfoil, use :meth:`reynolds_set`.
    """

    def __init__(self, data: np.ndarray):
        self.data = np.asarray(data, float)              # (n, 3, n_grid)
        self._a0 = np.radians(GRID_DEG[0])
        self._da = np.radians(GRID_DEG[1] - GRID_DEG[0])
        self._ng = len(GRID_DEG)

    @property
    def n(self) -> int:
        return self.data.shape[0]

    @classmethod
    def blend(cls, tables: list[PolarTable], thickness) -> StationPolars:
        thickness = np.atleast_1d(np.asarray(thickness, float))
        tabs = sorted(tables, key=lambda t: t.rel_thickness_pct)
        tt = np.array([t.rel_thickness_pct for t in tabs])
        grids = np.array([t.on_grid() for t in tabs])      # (m, 3, g)
        out = np.empty((len(thickness), 3, len(GRID_DEG)))
        for i, th in enumerate(thickness):
            if th <= tt[0] or len(tt) == 1:
                out[i] = grids[0]
            elif th >= tt[-1]:
                out[i] = grids[-1]
            else:
                j = int(np.searchsorted(tt, th)) - 1
                w = (th - tt[j]) / (tt[j + 1] - tt[j])
                out[i] = (1 - w) * grids[j] + w * grids[j + 1]
        return cls(out)

    @classmethod
    def from_weights(cls, tables: list[PolarTable], weights) -> StationPolars:
        """Station polars as weighted sums of ``tables``: ``weights`` (n_stations, n_tables),
        each row summing to 1 (a named polar per station is a one-hot row; a Bladed foil, a
        two-set blend in thickness, has two non-zero entries)."""
        w = np.atleast_2d(np.asarray(weights, float))
        if w.shape[1] != len(tables):
            raise PolarError(f"{w.shape[1]} weights per station for {len(tables)} polars")
        if not np.allclose(w.sum(axis=1), 1.0, atol=1e-9):
            raise PolarError("polar weights of a station must sum to 1")
        return cls(np.einsum("sm,mkg->skg", w, np.array([t.on_grid() for t in tables])))

    def stall_angles(self, search_deg: float = 30.0, min_cl_max: float = 0.3):
        """Angles of attack [rad] of maximum and minimum lift within +-``search_deg`` per
        station: (positive, negative) stall angles; NaN where the polar has no lift peak of
        ``min_cl_max`` (cylinders, near-cylindrical root sections)."""
        a = np.radians(GRID_DEG)
        cl = self.data[:, 0]
        pos = (a > 0) & (a <= np.radians(search_deg))
        neg = (a < 0) & (a >= -np.radians(search_deg))
        ip = np.argmax(np.where(pos, cl, -np.inf), axis=1)           # first peak above 0
        flipped = np.where(neg, cl, np.inf)[:, ::-1]                  # first trough below 0
        ineg = cl.shape[1] - 1 - np.argmin(flipped, axis=1)
        rows = np.arange(self.n)
        lifting = cl[rows, ip] >= min_cl_max
        return (np.where(lifting, a[ip], np.nan), np.where(lifting, a[ineg], np.nan))

    def with_stall(self, alpha_range_deg: float = 45.0) -> StationPolars:
        """Polars with the dynamic-stall rows (:func:`stall_grid`) appended: :meth:`rows`
        gives cl, cd, cm, f_st, cl_inv, cl_fs."""
        return StationPolars(np.concatenate(
            [self.data[:, :3], stall_grid(self.data[:, 0, :], alpha_range_deg)[0]], axis=1))

    def rows(self, alpha: np.ndarray, reynolds=None, alpha_f=None):
        """Every tabulated row at ``alpha`` (..., n): array (..., n, rows); with ``alpha_f``
        (tables of :meth:`with_stall`) also f_st at ``alpha_f``: (rows, f_st). ``reynolds``
        is ignored (one table per station)."""
        g = getattr(self, "_rows_data", None)
        if g is None:                   # (station, angle, row): contiguous gathers
            g = self._rows_data = np.ascontiguousarray(self.data.transpose(0, 2, 1))
        rows = np.arange(self.n)

        def at(a, table):
            x = (((np.asarray(a, float) + np.pi) % (2 * np.pi) - np.pi) - self._a0) / self._da
            i = np.minimum(x.astype(int), self._ng - 2)    # x >= 0: truncation is the floor
            w = x - i
            if table.ndim == 3:
                w = w[..., None]
            lo = table[rows, i]
            return lo + (table[rows, i + 1] - lo) * w
        out = at(alpha, g)
        return out if alpha_f is None else (out, at(alpha_f, g[..., 3]))

    def __call__(self, alpha: np.ndarray):
        """cl, cd, cm at ``alpha`` [rad] of shape (..., n): the last axis is the station."""
        alpha = np.asarray(alpha, float)
        if alpha.shape[-1] != self.n:
            raise ValueError(f"alpha has {alpha.shape[-1]} stations on its last axis, the "
                             f"polars {self.n}")
        wrapped = (alpha + np.pi) % (2 * np.pi) - np.pi
        x = (wrapped - self._a0) / self._da
        i = np.clip(np.floor(x).astype(int), 0, self._ng - 2)
        w = (x - i)[..., None]
        rows = np.arange(self.n)
        lo = self.data[rows, :, i]                    # (..., n, 3)
        hi = self.data[rows, :, i + 1]
        val = lo + (hi - lo) * w
        return val[..., 0], val[..., 1], val[..., 2]


def read_polar_csv(path) -> PolarTable:
    """Plain CSV with columns alpha_deg, cl, cd[, cm] (``#`` comments)."""
    path = Path(path)
    if not path.is_file():
        raise PolarError(f"{path}: polar file not found")
    df = pd.read_csv(path, comment="#", skipinitialspace=True)
    missing = [c for c in ("alpha_deg", "cl", "cd") if c not in df.columns]
    if missing:
        raise PolarError(f"{path}: missing column {missing[0]!r}")
    cm = df["cm"].to_numpy(float) if "cm" in df.columns else np.zeros(len(df))
    return PolarTable(np.radians(df["alpha_deg"].to_numpy(float)), df["cl"].to_numpy(float),
                      df["cd"].to_numpy(float), cm, name=path.stem)


def read_aerodyn(path) -> list[PolarTable]:
    """AeroDyn v1.01 airfoil file (one or more tables, each ending with ``EOT``)."""
    path = Path(path)
    if not path.is_file():
        raise PolarError(f"{path}: polar file not found")
    lines = path.read_text().splitlines()
    tables, i = [], 0
    try:
        n_tables = int(lines[3].split()[0])
        i = 4
        for _ in range(n_tables):
            reynolds = float(lines[i].split()[0]) * 1e6
            i += 11                          # Re, ctrl, alpha0, 2 stall angles, 2 slopes, ...
            rows = []
            while not lines[i].strip().upper().startswith("EOT"):
                parts = lines[i].split()
                if parts:
                    rows.append([float(p) for p in parts[:4]])
                i += 1
            i += 1
            r = np.array(rows)
            cm = r[:, 3] if r.shape[1] > 3 else np.zeros(len(r))
            tables.append(PolarTable(np.radians(r[:, 0]), r[:, 1], r[:, 2], cm,
                                     reynolds=reynolds, name=f"{path.stem} Re {reynolds:.3g}"))
    except (IndexError, ValueError) as exc:
        raise PolarError(f"{path}: not an AeroDyn v1.01 airfoil file near line {i + 1}: "
                         f"{exc}") from None
    return tables


def stall_grid(cl: np.ndarray, alpha_range_deg: float = 45.0):
    """Dynamic-stall tables from lift rows ``cl`` (n, grid) on :data:`GRID_DEG` (Hansen,
    Gaunaa & Madsen 2004): returns ((n, 3, grid) of f_st, cl_inv, cl_fs; alpha0 (n,) [rad];
    attached lift slope (n,) [1/rad]). See :class:`StallTables`."""
    g = np.radians(GRID_DEG)
    n = cl.shape[0]
    out = np.empty((n, 3, len(g)))
    alpha0, slopes = np.zeros(n), np.zeros(n)
    for i in range(n):
        c = cl[i]
        near = (g > np.radians(-15)) & (g < np.radians(10))
        idx = np.flatnonzero(near)
        cross = idx[:-1][np.sign(c[idx[:-1]]) != np.sign(c[idx[1:]])]
        if len(cross):
            j = cross[np.argmin(np.abs(g[cross]))]
            a0 = g[j] - c[j] * (g[j + 1] - g[j]) / (c[j + 1] - c[j])
        else:
            a0 = 0.0
        win = np.abs(g - a0) < np.radians(4.0)
        slope = np.polyfit(g[win] - a0, c[win], 1)[0] if win.sum() > 2 else 2 * np.pi
        slope = max(slope, 0.5)
        inv = slope * (g - a0)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(np.abs(inv) > 1e-9, c / inv, 1.0)
            f = np.where(ratio > 0.25, (2 * np.sqrt(np.clip(ratio, 0.25, None)) - 1) ** 2, 0.0)
        f = np.clip(f, 0.0, 1.0)
        far = np.abs(g - a0) > np.radians(alpha_range_deg)
        f[far] = 0.0
        attached = f >= 0.999
        f = np.where(attached, 1.0, f)
        inv = np.where(attached, c, inv)   # where the polar lies on or above the line
        with np.errstate(divide="ignore", invalid="ignore"):
            fs = np.where(attached, inv / 2, (c - f * inv) / (1 - f))
        fs[far] = c[far]
        out[i, 0], out[i, 1], out[i, 2] = f, inv, fs
        alpha0[i], slopes[i] = a0, slope
    return out, alpha0, slopes


class StallTables:
    """Per-station tables for Oye's dynamic-stall model (Hansen, Gaunaa & Madsen 2004):
    attached-flow lift ``cl_inv = cl_alpha (alpha - alpha0)``, static separation function
    ``f_st = (2 sqrt(cl / cl_inv) - 1)^2`` in [0, 1] and fully separated lift
    ``cl_fs = (cl - f_st cl_inv) / (1 - f_st)`` (cl_inv / 2 where f_st -> 1), on the common
    grid, within +-``alpha_range`` of alpha0 (outside: fully separated, static lift). Where the
    polar lies on or above the fitted attached line (f_st = 1), cl_inv is the static lift, so
    that ``f_st cl_inv + (1 - f_st) cl_fs`` reproduces the static polar exactly."""

    def __init__(self, polars: StationPolars, alpha_range_deg: float = 45.0):
        out, self.alpha0, self.slope = stall_grid(polars.data[:, 0, :], alpha_range_deg)
        self._tables = StationPolars(out)

    def __call__(self, alpha):
        """f_st, cl_inv, cl_fs at ``alpha`` (..., n)."""
        return self._tables(alpha)


class ReynoldsPolars:
    """One airfoil tabulated at several Reynolds numbers: cl, cd, cm at (alpha, Re), linear in
    alpha and in log(Re) between neighbouring tables (held at the end tables outside the
    range). Vectorised over any array shape."""

    def __init__(self, tables: list[PolarTable]):
        if not tables:
            raise PolarError("ReynoldsPolars needs at least one table")
        tabs = sorted(tables, key=lambda t: t.reynolds)
        re = np.array([t.reynolds for t in tabs], float)
        if np.any(re <= 0) or np.any(np.diff(re) <= 0):
            raise PolarError(f"Reynolds numbers must be positive and distinct: {re.tolist()}")
        self.reynolds = re
        self._log = np.log(re)
        self._grid = np.array([t.on_grid() for t in tabs])        # (m, 3, g)
        self._a0 = np.radians(GRID_DEG[0])
        self._da = np.radians(GRID_DEG[1] - GRID_DEG[0])

    def stall_tables(self, alpha_range_deg: float = 45.0) -> ReynoldsPolars:
        """The dynamic-stall tables (f_st, cl_inv, cl_fs; :func:`stall_grid`) of every
        Reynolds table, looked up at (alpha, Re) as the polars are."""
        out = copy.copy(self)
        out._grid = stall_grid(self._grid[:, 0, :], alpha_range_deg)[0]
        return out

    def with_stall(self, alpha_range_deg: float = 45.0) -> ReynoldsPolars:
        """Polars with the dynamic-stall rows appended: :meth:`rows` gives cl, cd, cm, f_st,
        cl_inv, cl_fs (one lookup for the unsteady model)."""
        out = copy.copy(self)
        out._grid = np.concatenate([self._grid[:, :3], self.stall_tables(
            alpha_range_deg)._grid], axis=1)
        return out

    def rows(self, alpha, reynolds, alpha_f=None):
        """Every tabulated row at (alpha, Re): array (..., rows). With ``alpha_f`` (tables of
        :meth:`with_stall`), also the separation function f_st at (alpha_f, Re): returns
        (rows, f_st). The per-step lookup of the unsteady model, on a flat (table x angle,
        row) copy of the grid and with the Reynolds weights computed once."""
        flat = getattr(self, "_flat", None)
        ng = self._grid.shape[2]
        if flat is None or flat.shape[1] != self._grid.shape[1]:
            flat = self._flat = np.ascontiguousarray(
                self._grid.transpose(0, 2, 1).reshape(-1, self._grid.shape[1]))
            self._flat_f = np.ascontiguousarray(flat[:, 3]) if flat.shape[1] > 3 else None
        re = np.asarray(reynolds, float)
        lr = np.log(np.minimum(np.maximum(re, self.reynolds[0]), self.reynolds[-1]))
        if len(self._log) == 1:
            base, wr = 0, np.zeros_like(lr)
            step = 0
        else:
            j = np.minimum(np.searchsorted(self._log, lr, side="right") - 1, len(self._log) - 2)
            j = np.maximum(j, 0)
            wr = (lr - self._log[j]) / (self._log[j + 1] - self._log[j])
            base, step = j * ng, ng

        def at(a, table, wr):
            x = (((np.asarray(a, float) + np.pi) % (2 * np.pi) - np.pi) - self._a0) / self._da
            i = np.minimum(x.astype(int), ng - 2)            # x >= 0: truncation is the floor
            k = base + i
            wa = x - i
            if table.ndim == 2:
                wa, wr = wa[..., None], wr[..., None]
            a0, a1, b0, b1 = table[k], table[k + 1], table[k + step], table[k + step + 1]
            lo = a0 + (a1 - a0) * wa
            return lo + (b0 + (b1 - b0) * wa - lo) * wr
        out = at(alpha, flat, wr)
        return out if alpha_f is None else (out, at(alpha_f, self._flat_f, wr))

    def __call__(self, alpha, reynolds):
        alpha = np.asarray(alpha, float)
        lr = np.log(np.clip(np.asarray(reynolds, float), self.reynolds[0], self.reynolds[-1]))
        alpha, lr = np.broadcast_arrays(alpha, lr)
        x = (((alpha + np.pi) % (2 * np.pi) - np.pi) - self._a0) / self._da
        i = np.clip(np.floor(x).astype(int), 0, self._grid.shape[2] - 2)
        wa = (x - i)[..., None]
        if len(self._log) == 1:
            j = np.zeros(alpha.shape, int)
            wr = np.zeros((*alpha.shape, 1))
        else:
            j = np.clip(np.searchsorted(self._log, lr, side="right") - 1, 0, len(self._log) - 2)
            wr = ((lr - self._log[j]) / (self._log[j + 1] - self._log[j]))[..., None]
        g = self._grid                       # g[j, :, i] has shape alpha.shape + (3,)
        lo_re = g[j, :, i] + (g[j, :, i + 1] - g[j, :, i]) * wa
        jj = np.minimum(j + 1, len(self._log) - 1)
        hi_re = g[jj, :, i] + (g[jj, :, i + 1] - g[jj, :, i]) * wa
        val = lo_re + (hi_re - lo_re) * wr
        return val[..., 0], val[..., 1], val[..., 2]


def read_cactus(path) -> list[PolarTable]:
    """CACTUS airfoil file (Sandia): one block per Reynolds number ('Reynolds Number: ...',
    header lines, 'AOA (deg) CL CD Cm25', rows)."""
    path = Path(path)
    if not path.is_file():
        raise PolarError(f"{path}: polar file not found")
    lines = path.read_text().splitlines()
    thickness = 0.0
    tables, re, rows = [], None, []

    def close():
        if re is not None and rows:
            r = np.array(rows)
            tables.append(PolarTable(np.radians(r[:, 0]), r[:, 1], r[:, 2], r[:, 3],
                                     rel_thickness_pct=100 * thickness, reynolds=re,
                                     name=f"{path.stem} Re {re:.3g}"))
    for k, line in enumerate(lines, 1):
        text = line.strip()
        if text.startswith("Thickness to Chord Ratio:"):
            thickness = float(text.split(":")[1])
        elif text.startswith("Reynolds Number:"):
            close()
            re, rows = float(text.split(":")[1]), []
        elif re is not None and text and (text[0].isdigit() or text[0] in "-+."):
            try:
                rows.append([float(v) for v in text.split()[:4]])
            except ValueError:
                raise PolarError(f"{path}: line {k}: cannot read {text!r}") from None
    close()
    if not tables:
        raise PolarError(f"{path}: no 'Reynolds Number:' blocks found")
    return tables
