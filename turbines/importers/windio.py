"""windIO v2 turbine file -> turbine definition (``flexrotor import windio``).

Read: ``assembly`` (blade count, rated power, cut-in and cut-out), the blade's reference axis,
outer shape (chord, twist, pitch-axis offset, relative thickness) and 6x6 elastic properties,
the airfoils (first polar set), the hub (diameter, cone, mass properties), the drivetrain
(tilt, overhang, nacelle mass properties, generator inertia, shaft spring and damper, gearbox),
the yaw mass, the tower (outer diameter, wall layers, elastic properties) and ``control``
(minimum and rated speed, fine pitch, optimal tip-speed ratio). A monopile or floater is not
imported: the tower is clamped at its base.

Frames (windIO -> this package): the blade reference axis x (towards the suction side,
negative = upwind prebend) is ``prebend_m`` along y_b, its y (sweep) ``presweep_m`` = -y
(sign unverified: the IEA files have no sweep); the 6x6 stiffness order is windIO's
(shear x, shear y, axial, bending about x, bending about y, torsion), x flapwise, so K44 is the
edgewise and K55 the flapwise bending stiffness. The off-diagonal couplings and the centre
offsets are dropped (all centres on the reference axis); the notes say so.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from ..definition import schema
from ..definition.tables import validate_frame
from ..definition.turbine import (
    Blade,
    Drivetrain,
    Layout,
    Material,
    Operation,
    Polar,
    RigidBody,
    Tower,
    TurbineDefinition,
)
from ..errors import DefinitionError
from .openfast import Imported


class _Doc:
    """Dotted access to the windIO mapping with errors naming the file and path."""

    def __init__(self, data, source: str):
        self.data, self.source = data, source

    def get(self, path: str, default=None, required: bool = True):
        node = self.data
        for key in path.split("."):
            if isinstance(node, dict) and key in node:
                node = node[key]
            elif not required:
                return default
            else:
                raise DefinitionError("missing in the windIO file", self.source, path)
        return node

    def number(self, path: str, default=None) -> float:
        v = self.get(path, default, required=default is None)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise DefinitionError("expected a finite number", self.source, path, v)
        return float(v)

    def series(self, path: str):
        """(grid, values) of a windIO {grid, values} entry, as float arrays."""
        node = self.get(path)
        try:
            g, v = np.asarray(node["grid"], float), np.asarray(node["values"], float)
        except (KeyError, TypeError, ValueError):
            raise DefinitionError("expected {grid, values} numbers", self.source, path) from None
        if g.shape != v.shape or not np.all(np.isfinite(v)):
            raise DefinitionError("grid and values differ in length or hold NaN", self.source,
                                  path)
        return g, v

    def column(self, path: str, key: str, grid):
        node = self.get(path)
        try:
            return np.interp(grid, np.asarray(node["grid"], float), np.asarray(node[key], float))
        except (KeyError, TypeError, ValueError):
            raise DefinitionError("missing or not numbers", self.source, f"{path}.{key}") from None


def _material(doc: _Doc, name: str) -> Material:
    for m in doc.get("materials"):
        if m.get("name") == name:
            return Material(density_kg_m3=float(m["rho"]), youngs_modulus_pa=float(np.ravel(
                m["E"])[0]), shear_modulus_pa=float(np.ravel(m["G"])[0]))
    raise DefinitionError("material not in the materials list", doc.source, "materials", name)


def _blade(doc: _Doc, notes):
    b = "components.blade"
    rg, rz = doc.series(f"{b}.reference_axis.z")
    ry = np.interp(rg, *doc.series(f"{b}.reference_axis.y"))
    rx = np.interp(rg, *doc.series(f"{b}.reference_axis.x"))
    arc_of = np.concatenate([[0.0], np.cumsum(np.sqrt(np.diff(rx)**2 + np.diff(ry)**2
                                                        + np.diff(rz)**2))])
    grid, chord = doc.series(f"{b}.outer_shape.chord")
    z = np.interp(grid, rg, rz)

    def at(name):
        return np.interp(grid, *doc.series(f"{b}.outer_shape.{name}"))
    geo = pd.DataFrame({
        "z_m": z - z[0], "chord_m": chord, "twist_deg": at("twist"),
        "rel_thickness_pct": 100 * at("rthick"), "x_pa": at("section_offset_y") / chord,
        "prebend_m": np.interp(grid, rg, rx), "presweep_m": -np.interp(grid, rg, ry),
        "arc_m": np.interp(grid, rg, arc_of)})
    geometry = validate_frame(geo, schema.BLADE_GEOMETRY, doc.source)
    ep = f"{b}.structure.elastic_properties"
    sg = np.asarray(doc.get(f"{ep}.stiffness_matrix.grid"), float)
    arc = np.interp(sg, rg, arc_of)

    def k(name):
        return doc.column(f"{ep}.stiffness_matrix", name, sg)

    def inertia(name):
        return doc.column(f"{ep}.inertia_matrix", name, sg)
    m = inertia("mass")
    zero = np.zeros_like(sg)
    # all centres on the reference axis, (0.5 - x_pa) chords ahead of the half chord
    ahead = (0.5 - np.interp(arc, geometry["arc_m"], geometry["x_pa"])) * np.interp(
        arc, geometry["arc_m"], geometry["chord_m"])
    struct = pd.DataFrame({
        "r_m": arc, "mass_kg_m": m, "ea_n": k("K33"), "ei_flap_nm2": k("K55"),
        "ei_edge_nm2": k("K44"), "gj_nm2": k("K66"), "ga_flap_n": k("K11"),
        "ga_edge_n": k("K22"), "principal_axis_deg": zero, "x_e_m": ahead, "y_e_m": zero,
        "x_s_m": ahead, "y_s_m": zero, "x_m_m": ahead, "y_m_m": zero,
        "ri_x_m": np.sqrt(inertia("i_flap") / m), "ri_y_m": np.sqrt(inertia("i_edge") / m)})
    notes.append("blade: 6x6 diagonal (K33 EA, K55 flap, K44 edge, K66 GJ, K11/K22 shear) and "
                 "inertia (mass, i_flap, i_edge); off-diagonal couplings, the elastic, shear and "
                 "mass centre offsets (cm_x, cm_y) and the principal-axis angle dropped")
    return struct, geometry


def _polars(doc: _Doc, notes):
    polars = []
    for i, af in enumerate(doc.get("airfoils")):
        where = f"airfoils[{i}]"
        try:
            rs = af["polars"][0]["re_sets"][0]
            # the union of the three grids (a cylinder gives cl at -180 and 180 only)
            alpha = np.unique(np.concatenate([np.asarray(rs[c]["grid"], float)
                                              for c in ("cl", "cd", "cm")] + [[0.0]]))
            table = pd.DataFrame({"alpha_deg": alpha, **{
                c: np.interp(alpha, rs[c]["grid"], rs[c]["values"]) for c in ("cl", "cd", "cm")}})
        except (KeyError, IndexError, TypeError, ValueError):
            raise DefinitionError("expected polars[0].re_sets[0] with cl, cd, cm", doc.source,
                                  where) from None
        if abs(alpha[0]) < 3.5:            # radians (windIO 1) to degrees
            table["alpha_deg"] = np.degrees(alpha)
        a_deg = table["alpha_deg"].to_numpy()
        if a_deg[0] > -180 + 1e-6 or a_deg[-1] < 180 - 1e-6:
            raise DefinitionError(f"the polar spans {a_deg[0]:g}..{a_deg[-1]:g} deg; the blade "
                                  "models need -180..180 (extrapolate it, e.g. Viterna)",
                                  doc.source, f"{where}.polars")
        polars.append(Polar(str(af["name"]), 100 * float(af["rthick"]),
                            float(rs.get("re", 0.0)),
                            validate_frame(table, schema.POLAR, f"{doc.source} {where}")))
    notes.append("airfoils: the first polar set (configuration) and its first Reynolds number; "
                 "stations blend the polars of neighbouring relative thickness, as WISDEM does")
    return tuple(polars)


def _tower(doc: _Doc, notes):
    t = "components.tower"
    g, z = doc.series(f"{t}.reference_axis.z")
    d = np.interp(g, *doc.series(f"{t}.outer_shape.outer_diameter"))
    ep = f"{t}.structure.elastic_properties"
    layers = doc.get(f"{t}.structure.layers")
    wall = sum(np.interp(g, *_Doc(ly, doc.source).series("thickness")) for ly in layers)
    mat = _material(doc, layers[0]["material"])
    ei = doc.column(f"{ep}.stiffness_matrix", "K44", g)
    gj = doc.column(f"{ep}.stiffness_matrix", "K66", g)
    mass = doc.column(f"{ep}.inertia_matrix", "mass", g)
    di = d - 2 * wall
    area = math.pi / 4 * (d**2 - di**2)
    # windIO towers step in section at every outer-shape station: repeat the heights so that
    # each segment keeps its own section (height column non-decreasing)
    sections = pd.DataFrame({
        "height_m": z - z[0], "diameter_m": d, "wall_thickness_m": wall, "mass_kg_m": mass,
        "ea_n": mat.youngs_modulus_pa * area, "ei_nm2": ei, "gj_nm2": gj,
        "ga_n": 0.5 * mat.shear_modulus_pa * area,
        "polar_inertia_kg_m": mass * (d**2 + di**2) / 8, "material": "steel",
        **_tower_drag(doc, t, g)})
    notes.append(f"tower: from its base at z = {z[0]:g} m (a monopile below is not imported: "
                 "clamped base); EI = K44, GJ = K66, mass with the outfitting from the elastic "
                 "properties; EA and kGA = 0.5 G A of the wall layers' steel tube")
    return Tower(validate_frame(sections, schema.TOWER, doc.source), {"steel": mat})


def _tower_drag(doc: _Doc, t: str, grid) -> dict:
    """The tower's drag coefficient column where the file gives ``outer_shape.cd``."""
    cd = doc.get(f"{t}.outer_shape.cd", required=False)
    if cd is None:
        return {}
    if isinstance(cd, (int, float)):
        return {"drag_coefficient": np.full(len(grid), float(cd))}
    return {"drag_coefficient": np.interp(grid, *doc.series(f"{t}.outer_shape.cd"))}


def _inertia_tensor(values):
    v = np.asarray(values, float)
    if v.size == 3:
        return np.diag(v)
    xx, yy, zz, xy, xz, yz = v[:6]
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def import_windio(path, name: str | None = None, rated_wind_m_s: float | None = None,
                  efficiency: float = 1.0) -> Imported:
    """Read a windIO v2 turbine file (YAML) into a :class:`TurbineDefinition`."""
    path = Path(path)
    if not path.is_file():
        raise DefinitionError("windIO file not found", str(path))
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise DefinitionError(f"invalid YAML: {str(exc).splitlines()[0]}", str(path)) from None
    try:
        return _import(_Doc(data, str(path)), path, name, rated_wind_m_s, efficiency)
    except DefinitionError:
        raise
    except (KeyError, IndexError, TypeError, ValueError) as exc:
        # a mapping entry the schema requires but the file lacks (or gives in another shape)
        raise DefinitionError(f"missing or malformed entry ({type(exc).__name__}: {exc})",
                              str(path)) from None


def _import(doc: _Doc, path: Path, name, rated_wind_m_s, efficiency) -> Imported:
    notes: list[str] = []
    struct, geometry = _blade(doc, notes)
    blade = Blade(structure=validate_frame(struct, schema.BLADE_STRUCTURE, doc.source),
                  geometry=geometry, polars=_polars(doc, notes))
    tower = _tower(doc, notes)
    dt = "components.drivetrain"
    tilt = doc.number(f"{dt}.outer_shape.uptilt")
    shaft_height = doc.number(f"{dt}.outer_shape.distance_tt_hub")
    layout = Layout(blade_count=int(doc.number("assembly.number_of_blades")),
                    hub_radius_m=doc.number("components.hub.diameter") / 2,
                    shaft_tilt_deg=tilt, cone_deg=doc.number("components.hub.cone_angle"),
                    overhang_m=doc.number(f"{dt}.outer_shape.overhang"),
                    shaft_height_m=shaft_height, tower_height_m=tower.height_m,
                    hub_height_m=tower.height_m + shaft_height)
    hub = doc.get("components.hub.elastic_properties")
    nac = doc.get(f"{dt}.elastic_properties")
    bodies = {
        "hub": RigidBody("hub", float(hub["mass"]), np.asarray(hub["location"], float),
                         _inertia_tensor(hub["inertia"]), "shaft", "windIO hub"),
        "nacelle": RigidBody("nacelle", float(nac["mass"]), np.asarray(nac["location"], float),
                             _inertia_tensor(nac["inertia"]), "tower_top",
                             "windIO drivetrain (nacelle) mass properties at its CG")}
    yaw = doc.get("components.yaw.elastic_properties", required=False)
    if yaw and float(yaw.get("mass", 0)) > 0:
        bodies["yaw"] = RigidBody("yaw", float(yaw["mass"]), np.asarray(yaw["location"], float),
                                  _inertia_tensor(yaw["inertia"]), "tower_top", "windIO yaw")
    gen = doc.get(f"{dt}.generator.elastic_properties")
    drivetrain = Drivetrain(
        gearbox_ratio=doc.number(f"{dt}.gearbox.gear_ratio", 1.0),
        generator_inertia_kgm2=float(np.ravel(gen["inertia"])[0]),
        shaft_stiffness_nm_rad=float(nac["spring_constant"]) if "spring_constant" in nac
        else None, shaft_damping_nms_rad=float(nac.get("damping_coefficient", 0.0)))
    efficiency = efficiency * doc.number(f"{dt}.gearbox.efficiency", 1.0)
    notes.append("drivetrain: gear ratio, the generator's axial inertia, the "
                 "drivetrain spring and damper; the nacelle body holds the drivetrain's mass "
                 "properties (generator mass included)")
    cut_in, cut_out = doc.number("assembly.cut_in_wind_speed"), doc.number(
        "assembly.cut_out_wind_speed")
    op = Operation(
        rated_power_w=doc.number("assembly.rated_power"),
        rated_rotor_speed_rpm=doc.number("control.rated_rotor_speed"),
        min_rotor_speed_rpm=doc.number("control.min_rotor_speed"),
        cut_in_wind_m_s=cut_in, cut_out_wind_m_s=cut_out,
        rated_wind_m_s=rated_wind_m_s if rated_wind_m_s is not None else 0.5 * (cut_in + cut_out),
        efficiency=efficiency, optimal_tsr=doc.number("control.optimal_tsr"),
        fine_pitch_deg=doc.number("control.fine_pitch"))
    notes.append(f"operation: speeds [rpm], fine pitch and optimal tip-speed ratio from control; "
                 f"efficiency {efficiency:g} (--efficiency times the gearbox's; windIO gives no "
                 "generator efficiency)")
    defn = TurbineDefinition(name=name or path.stem,
                             description=f"imported from windIO file {path.name}",
                             layout=layout, operation=op, blade=blade, tower=tower,
                             rigid_bodies=bodies, drivetrain=drivetrain)
    return Imported(defn, notes, [path])
