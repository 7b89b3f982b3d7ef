"""Column specifications of every distribution table in a turbine definition.

Frames (see :mod:`turbines.definition.frames` and ``docs/definition-format.md``):

* blade structure: along the curved centreline, in the report's local airfoil frame ``c2``
  (origin at half chord, ``x_c2`` to the leading edge, ``y_c2`` to the suction side, ``z_c2`` along
  the centreline to the tip); principal bending axes ``x_ec, y_ec`` through the elastic centre,
  rotated by ``principal_axis_deg`` (positive towards the suction side).
* blade geometry: along the straight pitch axis ``z_b`` of the blade root frame.
* tower: height above the tower base (global ``z``).
"""
from __future__ import annotations

from .tables import Column, TableSpec

#: mode families whose modal damping ratio a definition may give (``blade.damping``,
#: ``tower.damping``); the body models meet them at each family's first mode
BLADE_DAMPING_FAMILIES = ("flap", "edge", "torsion", "axial", "other")
TOWER_DAMPING_FAMILIES = ("fore-aft", "side-side", "torsion", "axial", "other")

BLADE_STRUCTURE = TableSpec(
    name="blade structure",
    station="r_m",
    columns=(
        Column("r_m", "m", "arc length along the curved centreline from the root", check="nonneg"),
        Column("mass_kg_m", "kg/m", "mass per unit length", check="positive"),
        Column("ea_n", "N", "axial stiffness at the elastic centre", check="positive"),
        Column("ei_flap_nm2", "N m^2", "bending stiffness about the principal x_ec axis (flapwise)",
               check="positive"),
        Column("ei_edge_nm2", "N m^2", "bending stiffness about the principal y_ec axis (edgewise)",
               check="positive"),
        Column("gj_nm2", "N m^2", "torsional stiffness about the shear centre", check="positive"),
        Column("ga_flap_n", "N", "shear stiffness k*G*A for shear along y_c2 (flapwise)",
               check="positive"),
        Column("ga_edge_n", "N", "shear stiffness k*G*A for shear along x_c2 (edgewise)",
               check="positive"),
        Column("principal_axis_deg", "deg",
               "structural twist theta_z from x_c2 to the principal x_ec axis, + to suction side"),
        Column("x_e_m", "m", "elastic centre offset from half chord along x_c2"),
        Column("y_e_m", "m", "elastic centre offset from half chord along y_c2"),
        Column("x_s_m", "m", "shear centre offset from half chord along x_c2"),
        Column("y_s_m", "m", "shear centre offset from half chord along y_c2"),
        Column("x_m_m", "m", "mass centre offset from half chord along x_c2"),
        Column("y_m_m", "m", "mass centre offset from half chord along y_c2"),
        Column("ri_x_m", "m",
               "radius of gyration for rotation about the principal x_ec axis at the elastic "
               "centre",
               check="nonneg"),
        Column("ri_y_m", "m",
               "radius of gyration for rotation about the principal y_ec axis at the elastic "
               "centre",
               check="nonneg"),
    ),
)

_UPPER = [(i, j) for i in range(1, 7) for j in range(i, 7)]
BLADE_MATRICES = TableSpec(
    name="blade 6x6 matrices",
    station="r_m",
    columns=(
        Column("r_m", "m", "arc length along the centreline", check="nonneg"),
        *(Column(f"k{i}{j}", "N, N m, N m^2",
                 f"stiffness K_{i}{j} at half chord, c2 axes (BECAS order: shear x, shear y, "
                 "axial, bending x, bending y, torsion)",
                 check="positive" if i == j else "any") for i, j in _UPPER),
        *(Column(f"m{i}{j}", "kg/m, kg, kg m", f"mass matrix M_{i}{j} at half chord, c2 axes",
                 check="nonneg" if i == j else "any") for i, j in _UPPER),
    ),
)

BLADE_GEOMETRY = TableSpec(
    name="blade geometry",
    station="z_m",
    columns=(
        Column("z_m", "m", "distance along the pitch axis z_b from the blade root", check="nonneg"),
        Column("chord_m", "m", "chord length", check="positive"),
        Column("twist_deg", "deg", "aerodynamic twist, positive with the leading edge upwind"),
        Column("rel_thickness_pct", "%", "relative thickness t/c", check="positive"),
        Column("x_pa", "-", "pitch axis position from the leading edge, fraction of chord",
               check="fraction"),
        Column("prebend_m", "m", "offset of the centreline from the pitch axis along y_b "
               "(negative = upwind)", required=False, default=0.0),
        Column("presweep_m", "m", "offset of the centreline from the pitch axis along x_b",
               required=False, default=0.0),
        Column("arc_m", "m", "arc length along the curved centreline at this station",
               required=False, check="nonneg"),
        Column("airfoil", "-", "name of the station's polar in the polar index (per-station "
               "assignment, blended linearly along z between stations); absent: the polars of "
               "neighbouring relative thickness are blended", required=False, kind="str"),
    ),
)

POLAR = TableSpec(
    name="polar",
    station="alpha_deg",
    min_rows=3,
    columns=(
        Column("alpha_deg", "deg", "angle of attack"),
        Column("cl", "-", "lift coefficient"),
        Column("cd", "-", "drag coefficient", check="nonneg"),
        Column("cm", "-", "pitching moment coefficient about the quarter chord (nose up +)",
               required=False, default=0.0),
    ),
)

POLAR_INDEX = TableSpec(
    name="polar index",
    min_rows=1,
    columns=(
        Column("name", "-", "polar name", kind="str"),
        Column("file", "-", "CSV file of the polar, relative to the index", kind="str"),
        Column("rel_thickness_pct", "%", "relative thickness of the airfoil", check="positive"),
        Column("reynolds", "-", "Reynolds number of the table (0 = not given)", required=False,
               check="nonneg", default=0.0),
    ),
)

TOWER = TableSpec(
    name="tower sections",
    station="height_m",
    allow_repeat=True,
    columns=(
        Column("height_m", "m", "height above the tower base", check="nonneg"),
        Column("diameter_m", "m", "outer diameter", check="positive"),
        Column("wall_thickness_m", "m", "wall thickness", check="positive"),
        Column("mass_kg_m", "kg/m", "mass per unit length", check="positive"),
        Column("ea_n", "N", "axial stiffness", check="positive"),
        Column("ei_nm2", "N m^2", "bending stiffness, fore-aft (and side-side unless "
               "ei_ss_nm2 is given)", check="positive"),
        Column("ei_ss_nm2", "N m^2", "side-side bending stiffness where it differs from the "
               "fore-aft one (ElastoDyn's TwSSStif)", required=False, check="positive"),
        Column("gj_nm2", "N m^2", "torsional stiffness", check="positive"),
        Column("ga_n", "N", "shear stiffness k*G*A", check="positive"),
        Column("polar_inertia_kg_m", "kg m", "mass polar moment of inertia per unit length",
               check="nonneg"),
        Column("material", "-", "material name (see tower.materials in turbine.yaml)", kind="str"),
        Column("drag_coefficient", "-", "cross-flow drag coefficient of the section (AeroDyn's "
               "TwrCd); with it, live-BEM HAWT runs load a flexible tower with its drag",
               required=False, check="nonneg"),
    ),
)
