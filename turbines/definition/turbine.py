"""Typed turbine definitions.

A :class:`TurbineDefinition` holds everything the structural and aerodynamic models need, in SI
units and in the frames of the IWT-7.5-164 report (see :mod:`turbines.definition.frames`). Scalars
come from
``turbine.yaml``; distributions are :class:`pandas.DataFrame` tables validated against
:mod:`turbines.definition.schema`. Construction from a mapping (``from_dict``) rejects unknown keys
and names
the offending field, file and value.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from ..errors import DefinitionError

FRAMES = ("tower_top", "shaft", "blade_root", "global")
#: frames in which the HAWT assembly places rigid bodies: tower_top bodies on the nacelle,
#: shaft bodies on the rotor, except ``generator_stator`` (shaft frame, on the nacelle)
ASSEMBLED_FRAMES = ("tower_top", "shaft")


def _number(value: Any, where: str, source: str, check: str = "any", integer: bool = False):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise DefinitionError("expected a number", source, where, value)
    if not math.isfinite(value):
        raise DefinitionError("not a finite number", source, where, value)
    if integer and int(value) != value:
        raise DefinitionError("expected an integer", source, where, value)
    rules = {"positive": value > 0, "nonneg": value >= 0, "fraction": 0 <= value <= 1}
    if check in rules and not rules[check]:
        text = {"positive": "must be > 0", "nonneg": "must be >= 0", "fraction": "must be in 0..1"}
        raise DefinitionError(text[check], source, where, value)
    return int(value) if integer else float(value)


def _check_keys(data: Any, allowed: set[str], required: set[str], where: str, source: str):
    if not isinstance(data, Mapping):
        raise DefinitionError("expected a mapping", source, where or "<top level>", data)
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise DefinitionError(f"unknown key; allowed keys: {sorted(allowed)}", source,
                              _join(where, unknown[0]), data[unknown[0]])
    missing = sorted(required - set(data))
    if missing:
        raise DefinitionError("missing required key", source, _join(where, missing[0]))


def _join(where: str, key: str) -> str:
    return f"{where}.{key}" if where else key


def scalars_from_dict(cls, data: Mapping, where: str, source: str):
    """Build a dataclass whose fields are numbers/strings, using field metadata for checks."""
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    required = {n for n, f in fields.items()
                if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING}
    _check_keys(data, set(fields), required, where, source)
    kwargs = {}
    for name, value in data.items():
        meta = fields[name].metadata
        kind = meta.get("kind", "float")
        w = _join(where, name)
        if kind == "str":
            if not isinstance(value, str):
                raise DefinitionError("expected a string", source, w, value)
            choices = meta.get("choices")
            if choices and value not in choices:
                raise DefinitionError(f"unknown option; choose one of {list(choices)}", source, w,
                                      value)
            kwargs[name] = value
        else:
            kwargs[name] = _number(value, w, source, meta.get("check", "any"), kind == "int")
    return cls(**kwargs)


def _num(unit: str, check: str = "any", doc: str = "", **kw):
    return field(metadata={"unit": unit, "check": check, "doc": doc}, **kw)


def linear_moment(x: np.ndarray, f: np.ndarray, power: int) -> float:
    """Exact integral of f(x) x**power dx for f linear between stations (power 0, 1 or 2)."""
    x0, x1, f0, f1 = x[:-1], x[1:], f[:-1], f[1:]
    h = x1 - x0
    if power == 0:
        seg = h * (f0 + f1) / 2
    elif power == 1:
        seg = h * (f0 * (2 * x0 + x1) + f1 * (x0 + 2 * x1)) / 6
    elif power == 2:
        seg = h * (f0 * (3 * x0**2 + 2 * x0 * x1 + x1**2)
                   + f1 * (x0**2 + 2 * x0 * x1 + 3 * x1**2)) / 12
    else:
        raise ValueError("power must be 0, 1 or 2")
    return float(seg.sum())


@dataclass(frozen=True)
class Layout:
    """Rotor and nacelle layout of a HAWT (report section 3.1, Table 3-1, Table 3-3).

    ``overhang_m`` is the horizontal distance from the tower axis upwind to the hub centre;
    ``shaft_height_m`` the height of the hub centre above the tower top plane. The main shaft is
    tilted by ``shaft_tilt_deg`` (rotor end up); blades are coned upwind by ``cone_deg``; rotation
    is
    clockwise seen from upwind.
    """

    blade_count: int = field(metadata={"kind": "int", "check": "positive", "unit": "-"})
    hub_radius_m: float = _num("m", "nonneg", "blade root distance from the shaft axis")
    shaft_tilt_deg: float = _num("deg", "any", "shaft tilt, rotor end up")
    cone_deg: float = _num("deg", "any", "cone of the pitch axis, upwind positive")
    overhang_m: float = _num("m", "any", "horizontal tower axis to hub centre, upwind positive")
    shaft_height_m: float = _num("m", "any", "hub centre above tower top")
    tower_height_m: float = _num("m", "positive", "tower top above tower base")
    hub_height_m: float = _num("m", "positive", "hub centre above tower base")

    def __post_init__(self):
        expect = self.tower_height_m + self.shaft_height_m
        if abs(self.hub_height_m - expect) > 0.05:
            raise DefinitionError(f"inconsistent with tower_height_m + shaft_height_m = {expect} m",
                                  None, "layout.hub_height_m", self.hub_height_m)


@dataclass(frozen=True)
class Operation:
    """Operating parameters (report Table 3-1). Speeds in rpm as the report gives them."""

    rated_power_w: float = _num("W", "positive", "rated electrical power incl. losses")
    rated_rotor_speed_rpm: float = _num("rpm", "positive")
    min_rotor_speed_rpm: float = _num("rpm", "nonneg")
    cut_in_wind_m_s: float = _num("m/s", "positive")
    rated_wind_m_s: float = _num("m/s", "positive")
    cut_out_wind_m_s: float = _num("m/s", "positive")
    efficiency: float = _num("-", "fraction", "total mechanical and electrical efficiency")
    air_density_kg_m3: float = _num("kg/m^3", "positive", default=1.225)
    gravity_m_s2: float = _num("m/s^2", "nonneg", default=9.81)
    optimal_tsr: float | None = _num("-", "positive", "below-rated tip-speed ratio (absent: the "
                                     "Cp-maximising one of the steady BEM)", default=None)
    fine_pitch_deg: float | None = _num("deg", "any", "below-rated pitch (absent: the "
                                        "Cp-maximising one)", default=None)

    def __post_init__(self):
        if self.min_rotor_speed_rpm > self.rated_rotor_speed_rpm:
            raise DefinitionError("larger than rated_rotor_speed_rpm", None,
                                  "operation.min_rotor_speed_rpm", self.min_rotor_speed_rpm)
        if not self.cut_in_wind_m_s < self.rated_wind_m_s < self.cut_out_wind_m_s:
            raise DefinitionError("wind speeds must satisfy cut_in < rated < cut_out", None,
                                  "operation.rated_wind_m_s", self.rated_wind_m_s)


@dataclass(frozen=True)
class Drivetrain:
    """Geared or direct drivetrain between the rotor and the generator (ElastoDyn's
    DRIVETRAIN block). ``generator_inertia_kgm2`` is about the generator (high-speed) shaft;
    the rotor side sees it times ``gearbox_ratio``^2. ``shaft_stiffness_nm_rad`` and
    ``shaft_damping_nms_rad`` are the low-speed-shaft equivalent torsional spring and damper;
    without a stiffness the shaft is rigid and the generator inertia is added to the rotor.
    Losses are ``operation.efficiency`` (the importers fold the gearbox's into it)."""

    gearbox_ratio: float = _num("-", "positive", "generator speed / rotor speed", default=1.0)
    generator_inertia_kgm2: float = _num("kg m^2", "nonneg", "about the generator shaft",
                                         default=0.0)
    shaft_stiffness_nm_rad: float | None = _num("N m/rad", "positive", "low-speed-shaft "
                                                "equivalent torsional stiffness", default=None)
    shaft_damping_nms_rad: float = _num("N m s/rad", "nonneg", "low-speed-shaft equivalent "
                                        "torsional damping", default=0.0)

    def __post_init__(self):
        if self.shaft_stiffness_nm_rad is not None and self.generator_inertia_kgm2 <= 0:
            raise DefinitionError("a flexible shaft needs the generator inertia it twists "
                                  "against (> 0)", None, "drivetrain.generator_inertia_kgm2",
                                  self.generator_inertia_kgm2)

    @property
    def rotor_side_generator_inertia_kgm2(self) -> float:
        """Generator inertia seen by the rotor, J_g N^2 [kg m^2]."""
        return self.generator_inertia_kgm2 * self.gearbox_ratio**2

    @property
    def flexible(self) -> bool:
        return self.shaft_stiffness_nm_rad is not None


@dataclass(frozen=True, eq=False)
class RigidBody:
    """A rigid component: mass, centre of gravity and inertia tensor at the CG.

    ``cg_m`` and the inertia axes are given in the named ``frame`` (see
    :mod:`turbines.definition.frames`):
    ``tower_top`` (x downwind, z up, origin on the tower axis at the tower top plane) or ``shaft``
    (x along the tilted shaft axis, pointing downwind, origin at the hub centre).
    """

    name: str
    mass_kg: float
    cg_m: np.ndarray
    inertia_kgm2: np.ndarray
    frame: str
    description: str = ""

    @classmethod
    def from_dict(cls, name: str, data: Mapping, source: str) -> RigidBody:
        where = f"rigid_bodies.{name}"
        _check_keys(data, {"mass_kg", "cg_m", "inertia_kgm2", "frame", "description"},
                    {"mass_kg", "cg_m", "inertia_kgm2", "frame"}, where, source)
        mass = _number(data["mass_kg"], f"{where}.mass_kg", source, "positive")
        frame = data["frame"]
        if frame not in FRAMES:
            raise DefinitionError(f"unknown frame; choose one of {list(FRAMES)}", source,
                                  f"{where}.frame", frame)
        if frame not in ASSEMBLED_FRAMES:
            raise DefinitionError(f"a HAWT assembles rigid bodies in the frames "
                                  f"{list(ASSEMBLED_FRAMES)} only (a blade mass belongs in the "
                                  "blade structure table)", source, f"{where}.frame", frame)
        cg = _vector(data["cg_m"], 3, f"{where}.cg_m", source)
        inertia = _inertia(data["inertia_kgm2"], f"{where}.inertia_kgm2", source)
        return cls(name, mass, cg, inertia, frame, str(data.get("description", "")))

    def to_dict(self) -> dict:
        out = {"frame": self.frame, "mass_kg": self.mass_kg, "cg_m": self.cg_m.tolist(),
               "inertia_kgm2": self.inertia_kgm2.tolist()}
        if self.description:
            out["description"] = self.description
        return out

    def __eq__(self, other):
        return (isinstance(other, RigidBody) and self.to_dict() == other.to_dict()
                and self.name == other.name)


def damping_ratios(value, families, where: str, source: str) -> dict[str, float]:
    """A ``{family: ratio}`` mapping of modal damping ratios (0 <= ratio < 1)."""
    if not isinstance(value, Mapping):
        raise DefinitionError("expected a mapping of mode family to damping ratio", source,
                              where, value)
    out = {}
    for fam, ratio in value.items():
        if fam not in families:
            raise DefinitionError(f"unknown mode family; choose from {list(families)}", source,
                                  f"{where}.{fam}", ratio)
        r = _number(ratio, f"{where}.{fam}", source, "nonneg")
        if r >= 1:
            raise DefinitionError("a damping ratio must be < 1", source, f"{where}.{fam}", r)
        out[fam] = r
    return out


def _vector(value, n, where, source) -> np.ndarray:
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise DefinitionError(f"expected a list of {n} numbers", source, where, value)
    return np.array([_number(v, f"{where}[{i}]", source) for i, v in enumerate(value)])


def _inertia(value, where, source) -> np.ndarray:
    """Accept [Ixx, Iyy, Izz] or a symmetric 3x3 list; check it is a physical inertia tensor."""
    if isinstance(value, (list, tuple)) and len(value) == 3 and all(
            isinstance(v, (list, tuple)) for v in value):
        mat = np.array([_vector(row, 3, f"{where}[{i}]", source) for i, row in enumerate(value)])
    else:
        mat = np.diag(_vector(value, 3, where, source))
    if not np.allclose(mat, mat.T, rtol=1e-9, atol=1e-9 * np.abs(mat).max()):
        raise DefinitionError("inertia tensor must be symmetric", source, where, value)
    eig = np.linalg.eigvalsh(mat)
    tol = 1e-9 * max(eig.max(), 1.0)
    if eig.min() < -tol or 2 * eig.max() > eig.sum() + tol:
        raise DefinitionError("not a physical inertia tensor (principal moments must be >= 0 and "
                              "satisfy the triangle inequality)", source, where, value)
    return mat


@dataclass(frozen=True)
class Polar:
    """Airfoil polar: ``table`` has alpha_deg (-180..180), cl, cd, cm."""

    name: str
    rel_thickness_pct: float
    reynolds: float
    table: pd.DataFrame = field(compare=False)

    def __eq__(self, other):
        return (isinstance(other, Polar) and (self.name, self.rel_thickness_pct, self.reynolds)
                == (other.name, other.rel_thickness_pct, other.reynolds)
                and self.table.equals(other.table))


@dataclass(frozen=True, eq=False)
class Blade:
    """One blade: structure along the centreline, geometry along the pitch axis, polars."""

    structure: pd.DataFrame
    geometry: pd.DataFrame
    polars: tuple[Polar, ...]
    matrices: pd.DataFrame | None = None
    #: modal damping ratios [-] per family (``flap``, ``edge``, ...); None: the package's
    damping: dict[str, float] | None = None

    def __eq__(self, other):
        if not isinstance(other, Blade) or self.damping != other.damping:
            return False
        same_m = (self.matrices is None and other.matrices is None) or (
            self.matrices is not None and other.matrices is not None
            and self.matrices.equals(other.matrices))
        return (self.structure.equals(other.structure) and self.geometry.equals(other.geometry)
                and self.polars == other.polars and same_m)

    @property
    def length_m(self) -> float:
        """Blade length along the pitch axis z_b [m] (last geometry station)."""
        return float(self.geometry["z_m"].iloc[-1])

    @property
    def arc_length_m(self) -> float:
        """Arc length of the curved centreline [m] (last structural station)."""
        return float(self.structure["r_m"].iloc[-1])

    @property
    def mass_kg(self) -> float:
        """Blade mass [kg]: trapezoidal integral of mass per length over the centreline."""
        s = self.structure
        return float(np.trapezoid(s["mass_kg_m"], s["r_m"]))

    @property
    def first_mass_moment_kgm(self) -> float:
        """First mass moment about the root along the centreline, integral of m r dr [kg m]
        (exact for mass per length linear between stations)."""
        s = self.structure
        return linear_moment(s["r_m"].to_numpy(), s["mass_kg_m"].to_numpy(), 1)


@dataclass(frozen=True)
class Material:
    density_kg_m3: float = _num("kg/m^3", "positive")
    youngs_modulus_pa: float = _num("Pa", "positive")
    shear_modulus_pa: float = _num("Pa", "positive")


@dataclass(frozen=True, eq=False)
class Tower:
    """Tower sections from the base (height 0) to the top, with named materials."""

    sections: pd.DataFrame
    materials: dict[str, Material]
    #: modal damping ratios [-] per family (``fore-aft``, ``side-side``, ...); None: default
    damping: dict[str, float] | None = None

    def __eq__(self, other):
        return (isinstance(other, Tower) and self.sections.equals(other.sections)
                and self.materials == other.materials and self.damping == other.damping)

    @property
    def height_m(self) -> float:
        return float(self.sections["height_m"].iloc[-1] - self.sections["height_m"].iloc[0])

    @property
    def mass_kg(self) -> float:
        """Tower mass [kg], linear mass-per-length between stations."""
        s = self.sections
        return float(np.trapezoid(s["mass_kg_m"], s["height_m"]))


@dataclass(frozen=True, eq=False)
class TurbineDefinition:
    """A complete horizontal-axis turbine definition (report frames, SI units)."""

    name: str
    description: str
    layout: Layout
    operation: Operation
    blade: Blade
    tower: Tower
    rigid_bodies: dict[str, RigidBody]
    variant: str | None = None
    variants: tuple[str, ...] = ()
    kind: str = "hawt"
    drivetrain: Drivetrain | None = None

    def __eq__(self, other):
        return isinstance(other, TurbineDefinition) and all(
            getattr(self, f.name) == getattr(other, f.name)
            for f in dataclasses.fields(self) if f.name != "variants")

    @property
    def rna_mass_kg(self) -> float:
        """Rotor-nacelle assembly mass [kg]: all rigid bodies plus the blades."""
        return sum(b.mass_kg for b in self.rigid_bodies.values()) + \
            self.layout.blade_count * self.blade.mass_kg

    @property
    def rotor_diameter_m(self) -> float:
        """Coned rotor diameter [m], 2 (R_hub + l_B cos(cone)), as report Table 3-1 (D_R)."""
        lay = self.layout
        return 2.0 * (lay.hub_radius_m + self.blade.length_m * math.cos(math.radians(lay.cone_deg)))

    @property
    def nominal_rotor_diameter_m(self) -> float:
        """Unconed rotor diameter [m], 2 (R_hub + l_B) (report D_RN)."""
        return 2.0 * (self.layout.hub_radius_m + self.blade.length_m)

    def summary(self) -> dict:
        """Headline numbers (SI) for ``flexrotor info``."""
        return {
            "name": self.name,
            "variant": self.variant,
            "kind": self.kind,
            "blade_count": self.layout.blade_count,
            "blade_length_m": self.blade.length_m,
            "blade_arc_length_m": self.blade.arc_length_m,
            "blade_mass_kg": self.blade.mass_kg,
            "blade_first_mass_moment_kgm": self.blade.first_mass_moment_kgm,
            "tower_height_m": self.tower.height_m,
            "tower_mass_kg": self.tower.mass_kg,
            "rna_mass_kg": self.rna_mass_kg,
            "rotor_diameter_m": self.rotor_diameter_m,
            "nominal_rotor_diameter_m": self.nominal_rotor_diameter_m,
            "hub_height_m": self.layout.hub_height_m,
            "rated_power_w": self.operation.rated_power_w,
            "n_blade_structure_stations": len(self.blade.structure),
            "n_blade_geometry_stations": len(self.blade.geometry),
            "n_polars": len(self.blade.polars),
            "n_tower_stations": len(self.tower.sections),
            "n_blade_matrix_stations": (0 if self.blade.matrices is None
                                        else len(self.blade.matrices)),
            "drivetrain": (None if self.drivetrain is None
                           else dataclasses.asdict(self.drivetrain)),
            "variants": list(self.variants),
        }
