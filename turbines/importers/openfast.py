"""OpenFAST deck -> turbine definition (``flexrotor import openfast``).

Read: the main ``.fst`` (environment, module files), ElastoDyn (layout, masses and inertias,
drivetrain, blade and tower files), the AeroDyn 15 blade file (chord, twist, airfoil per node)
and AirfoilInfo polars, the AeroDyn tower nodes (diameter), ServoDyn (efficiency) and, when
given, a BeamDyn blade (6x6 stiffness and mass) and a ROSCO ``DISCON.IN`` (rated power and
speed, minimum speed, fine pitch, optimal tip-speed ratio).

Frames (ElastoDyn -> this package, ``turbines.definition.frames``): ElastoDyn's ``ShftTilt`` and
``PreCone`` are negative for a rotor tilted up and coned upwind, the report's ``shaft_tilt_deg``
and ``cone_deg`` positive; ``OverHang`` (along the tilted shaft, negative upwind) becomes the
horizontal overhang and the hub height above the tower top. ElastoDyn puts the blade root
``HubRad`` from the apex along the coned blade axis, this package at ``hub_radius_m`` in the
rotor plane (1.5 m and 2.5 deg: 1.4 mm radially, 65 mm axially). Every choice the deck leaves
open is returned as a note (written to the output's PROVENANCE.md).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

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
from .openfast_files import FastFile, read_airfoil, read_beamdyn_blade, read_fast_file

#: ElastoDyn-only blades are rigid in extension and torsion; these ratios, from the BeamDyn
#: model of the NREL 5 MW blade (root to mid-span), give the beam model finite values
ED_E_OVER_RHO = 1.2e7          # EA / (mass per length) [m^2/s^2]
ED_GJ_RATIO = 0.2              # GJ / sqrt(EI_flap EI_edge) [-]
ED_GA_RATIO = 0.1              # kGA / EA [-]
STEEL = Material(density_kg_m3=7850.0, youngs_modulus_pa=2.1e11, shear_modulus_pa=8.08e10)


@dataclass
class Imported:
    """An imported definition, the notes on what was assumed, and the source files."""

    definition: TurbineDefinition
    notes: list[str] = field(default_factory=list)
    sources: list[Path] = field(default_factory=list)


def _thickness(af: dict, path: Path) -> float:
    """Relative thickness [%]: the file's RelThickness, else from the airfoil's name
    (Cylinder: 100, DUxx: xx, NACA 64-618 (NREL names NACA64): 18)."""
    if af["rel_thickness"] is not None:
        return 100.0 * af["rel_thickness"] if af["rel_thickness"] <= 1 else af["rel_thickness"]
    name = af["name"].lower()
    if "cylinder" in name or "circular" in name:
        return 100.0
    if name.startswith("naca64"):
        return 18.0
    m = re.match(r"[a-z_]*?(\d{2})", name)
    if m:
        return float(m.group(1))
    raise DefinitionError("no RelThickness in the airfoil file and none in its name", str(path))


def _airfoils(ad: FastFile, notes):
    names = ad.lists.get("AFNames") or [ad.string("AFNames")]
    n = int(ad.number("NumAFfiles"))
    if len(names) != n:
        raise DefinitionError(f"NumAFfiles is {n} but {len(names)} AFNames follow", str(ad.path),
                              "AFNames")
    polars, paths = [], []
    for rel in names:
        path = (ad.path.parent / rel).resolve()
        af = read_airfoil(path)
        if af["alpha_deg"][0] > -180 + 1e-6 or af["alpha_deg"][-1] < 180 - 1e-6:
            raise DefinitionError(f"the polar spans {af['alpha_deg'][0]:g}.."
                                  f"{af['alpha_deg'][-1]:g} deg; the blade models need "
                                  "-180..180 (extrapolate it, e.g. Viterna, before importing)",
                                  str(path), "NumAlf")
        table = pd.DataFrame({"alpha_deg": af["alpha_deg"], "cl": af["cl"], "cd": af["cd"],
                              "cm": af["cm"]})
        table = validate_frame(table, schema.POLAR, str(path))
        polars.append(Polar(af["name"], _thickness(af, path), af["reynolds"], table))
        paths.append(path)
    notes.append("airfoils: the first table of each AirfoilInfo file; relative thickness from "
                 "the file's name where it gives none (Cylinder 100 %, DUxx xx %, NACA64 18 %)")
    return polars, paths


def _geometry(adb: FastFile, polars, pitch_axis):
    t = adb.table("NumBlNds", 7)
    z = t[:, 0]
    ids = t[:, 6].astype(int)
    if ids.min() < 1 or ids.max() > len(polars):
        raise DefinitionError(f"BlAFID must lie in 1..{len(polars)}", str(adb.path), "BlAFID",
                              int(ids.max()))
    geo = pd.DataFrame({
        "z_m": z, "chord_m": t[:, 5], "twist_deg": t[:, 4],
        "rel_thickness_pct": [polars[i - 1].rel_thickness_pct for i in ids],
        "x_pa": pitch_axis(z), "airfoil": [polars[i - 1].name for i in ids]})
    return validate_frame(geo, schema.BLADE_GEOMETRY, str(adb.path))


def _blade_structure(edb: FastFile, length: float, chord_at, beamdyn: Path | None, notes):
    t = edb.table("NBlInpSt", 6)
    r = t[:, 0] * length
    adj_m = edb.number("AdjBlMs", 1.0)
    adj_f, adj_e = edb.number("AdjFlSt", 1.0), edb.number("AdjEdSt", 1.0)
    m = t[:, 3] * adj_m
    ei_f, ei_e = t[:, 4] * adj_f, t[:, 5] * adj_e
    x_pa = t[:, 1]
    # the ElastoDyn blade's axes lie on the pitch axis, (0.5 - PitchAxis) chords ahead of the
    # half chord (x_c2 points to the leading edge); its structural twist is the aerodynamic one
    # where the two agree (principal axes along the chord)
    offset = (0.5 - x_pa) * chord_at(r)
    zero = np.zeros_like(r)
    if beamdyn is None:
        ea = ED_E_OVER_RHO * m
        gj = ED_GJ_RATIO * np.sqrt(ei_f * ei_e)
        ga = ED_GA_RATIO * ea
        ri_x, ri_y = np.sqrt(ei_f / ea), np.sqrt(ei_e / ea)      # homogeneous section
        notes.append(f"blade: ElastoDyn has no axial, torsion or shear stiffness; assumed "
                     f"EA = {ED_E_OVER_RHO:.3g} m, GJ = {ED_GJ_RATIO} sqrt(EI_flap EI_edge), "
                     f"kGA = {ED_GA_RATIO} EA (ratios of the NREL 5 MW BeamDyn blade); "
                     "radii of gyration sqrt(EI/EA) (homogeneous section; ElastoDyn has no "
                     "rotary inertia)")
    else:
        eta, K, M = read_beamdyn_blade(beamdyn)
        at = np.interp
        s = eta * length

        def col(A, i, j):
            return at(r, s, A[:, i, j])
        ea, gj = col(K, 2, 2), col(K, 5, 5)
        ga = np.sqrt(col(K, 0, 0) * col(K, 1, 1))
        mb = col(M, 0, 0)
        ri_x = np.sqrt(col(M, 4, 4) / mb)     # about the flap axis (pairs with K55, flap)
        ri_y = np.sqrt(col(M, 3, 3) / mb)
        notes.append(f"blade: EA, GJ, kGA and the rotary inertias from the BeamDyn blade "
                     f"{beamdyn.name} (K33, K66, sqrt(K11 K22), M55, M44), flap and edge "
                     "stiffness and mass from ElastoDyn; off-diagonal 6x6 terms dropped")
    struct = pd.DataFrame({
        "r_m": r, "mass_kg_m": m, "ea_n": ea, "ei_flap_nm2": ei_f, "ei_edge_nm2": ei_e,
        "gj_nm2": gj, "ga_flap_n": ga, "ga_edge_n": ga,
        "principal_axis_deg": zero, "x_e_m": offset, "y_e_m": zero, "x_s_m": offset,
        "y_s_m": zero, "x_m_m": offset, "y_m_m": zero, "ri_x_m": ri_x, "ri_y_m": ri_y})
    notes.append(f"blade: mass density times AdjBlMs = {adj_m:g}; elastic, shear and mass "
                 "centres on the pitch axis; principal axes along the chord")
    return validate_frame(struct, schema.BLADE_STRUCTURE, str(edb.path))


def _tower(ed: FastFile, edt: FastFile, ad: FastFile, notes):
    t = edt.table("NTwInpSt", 4)
    height = ed.number("TowerHt") - ed.number("TowerBsHt", 0.0)
    h = t[:, 0] * height
    m = t[:, 1] * edt.number("AdjTwMa", 1.0)
    ei_fa = t[:, 2] * edt.number("AdjFASt", 1.0)
    ei_ss = t[:, 3] * edt.number("AdjSSSt", 1.0)
    differ = np.max(np.abs(ei_ss / ei_fa - 1)) > 1e-9
    if ad.has("NumTwrNds"):
        tw = ad.table("NumTwrNds", 3)
        base = ed.number("TowerBsHt", 0.0)
        diameter = np.interp(h + base, tw[:, 0], tw[:, 1])
        drag = np.interp(h + base, tw[:, 0], tw[:, 2])
    else:
        raise DefinitionError("no tower nodes (NumTwrNds) in the AeroDyn file for the tower "
                              "diameter", str(ad.path), "NumTwrNds")
    E, G = STEEL.youngs_modulus_pa, STEEL.shear_modulus_pa
    inner4 = diameter**4 - 64 * ei_fa / (math.pi * E)
    if np.any(inner4 <= 0):
        raise DefinitionError("tower stiffness too large for a steel tube of the AeroDyn "
                              "diameter", str(edt.path), "TwFAStif")
    d_in = inner4**0.25
    area = math.pi / 4 * (diameter**2 - d_in**2)
    sections = pd.DataFrame({
        "height_m": h, "diameter_m": diameter, "wall_thickness_m": (diameter - d_in) / 2,
        "mass_kg_m": m, "ea_n": E * area, "ei_nm2": ei_fa, "gj_nm2": 2 * G * ei_fa / E,
        "ga_n": 0.5 * G * area, "polar_inertia_kg_m": m * (diameter**2 + d_in**2) / 8,
        "material": "steel", **({"ei_ss_nm2": ei_ss} if differ else {}),
        "drag_coefficient": drag})
    notes.append("tower: a steel tube (E 210 GPa, G 80.8 GPa) of the AeroDyn diameter whose wall "
                 "gives ElastoDyn's fore-aft bending stiffness (side-side its own where it "
                 "differs); mass per length from ElastoDyn (effective "
                 f"density {np.mean(m / area):.0f} kg/m^3 incl. flanges and paint); GJ = 2 G I, "
                 "kGA = 0.5 G A (thin tube); drag coefficient AeroDyn's TwrCd")
    damping = {"fore-aft": edt.number("TwrFADmp(1)") / 100,
               "side-side": edt.number("TwrSSDmp(1)") / 100}
    return Tower(validate_frame(sections, schema.TOWER, str(edt.path)), {"steel": STEEL},
                 damping)


def _bodies(ed: FastFile, notes):
    bodies = {}
    j_hub = ed.number("HubIner")
    bodies["hub"] = RigidBody("hub", ed.number("HubMass"), np.array([ed.number("HubCM"), 0, 0]),
                              np.diag([j_hub, j_hub / 2, j_hub / 2]), "shaft",
                              "ElastoDyn hub; perpendicular inertias assumed HubIner / 2")
    m_nac = ed.number("NacMass")
    cg = np.array([ed.number("NacCMxn"), ed.number("NacCMyn"), ed.number("NacCMzn")])
    j_yaw = ed.number("NacYIner") - m_nac * (cg[0]**2 + cg[1]**2)   # about the CG
    if j_yaw <= 0:
        raise DefinitionError("NacYIner smaller than the nacelle mass's own yaw inertia about "
                              "the yaw axis", str(ed.path), "NacYIner", ed.number("NacYIner"))
    bodies["nacelle"] = RigidBody("nacelle", m_nac, cg, np.diag([j_yaw / 2, j_yaw / 2, j_yaw]),
                                  "tower_top", "ElastoDyn nacelle; yaw inertia moved to the CG, "
                                  "roll and nod assumed half of it (ElastoDyn has neither)")
    if ed.number("YawBrMass", 0.0) > 0:
        m = ed.number("YawBrMass")
        bodies["yaw_bearing"] = RigidBody("yaw_bearing", m, np.zeros(3), np.zeros((3, 3)),
                                          "tower_top", "ElastoDyn yaw bearing (point mass)")
    notes.append("rigid bodies: hub (HubMass, HubIner), nacelle (NacMass, NacYIner at its CG); "
                 "the generator inertia is in the drivetrain section")
    for label in ("TipMass(1)", "PtfmMass"):
        if ed.number(label, 0.0) != 0:
            notes.append(f"not imported: {label} = {ed.number(label):g} (no slot)")
    return bodies


def import_openfast(fst, name: str | None = None, beamdyn=None, discon=None,
                    cut_in_m_s: float = 3.0, cut_out_m_s: float = 25.0,
                    rated_wind_m_s: float | None = None) -> Imported:
    """Read an OpenFAST deck into a :class:`TurbineDefinition`.

    ``beamdyn``: a BeamDyn blade file for the axial, torsion and shear stiffness and the rotary
    inertia (else the deck's BDBldFile(1), else ElastoDyn-only assumptions). ``discon``: a
    ROSCO DISCON.IN for the operating point (else ServoDyn's DLL_InFile when it names one).
    ``rated_wind_m_s`` defaults to a placeholder between cut-in and cut-out that the caller
    replaces by the steady BEM's value (``flexrotor import`` does).
    """
    main = read_fast_file(fst)
    notes: list[str] = []
    ed = read_fast_file(main.file("EDFile"))
    ad = read_fast_file(main.file("AeroFile"))
    sources = [main.path, ed.path, ad.path]
    edb = read_fast_file(ed.file("BldFile(1)"))
    edt = read_fast_file(ed.file("TwrFile"))
    adb = read_fast_file(ad.file("ADBlFile(1)"))
    sources += [edb.path, edt.path, adb.path]
    if beamdyn is None and main.has("BDBldFile(1)") and main.file("BDBldFile(1)") is not None:
        bd_main = read_fast_file(main.file("BDBldFile(1)"))
        beamdyn = bd_main.file("BldFile")
    beamdyn = Path(beamdyn).resolve() if beamdyn is not None else None
    if beamdyn is not None:
        sources.append(beamdyn)
    polars, af_paths = _airfoils(ad, notes)
    sources += af_paths
    length = ed.number("TipRad") - ed.number("HubRad")
    bt = edb.table("NBlInpSt", 6)
    aero_nodes = adb.table("NumBlNds", 7)

    def pitch_axis(z):
        return np.interp(z / length, bt[:, 0], bt[:, 1])

    def chord_at(r):
        return np.interp(r, aero_nodes[:, 0], aero_nodes[:, 5])
    geometry = _geometry(adb, polars, pitch_axis)
    structure = _blade_structure(edb, length, chord_at, beamdyn, notes)
    blade = Blade(structure=structure, geometry=geometry, polars=tuple(polars),
                  damping={"flap": edb.number("BldFlDmp(1)") / 100,
                           "edge": edb.number("BldEdDmp(1)") / 100})
    tower = _tower(ed, edt, ad, notes)
    notes.append("damping: ElastoDyn's first flap and edge mode (BldFlDmp(1), BldEdDmp(1)) and "
                 "tower fore-aft and side-side (TwrFADmp(1), TwrSSDmp(1)) ratios as the "
                 "families' ratios")
    tilt = -ed.number("ShftTilt")
    over = -ed.number("OverHang")            # along the shaft, upwind positive
    shaft_height = ed.number("Twr2Shft") + over * math.sin(math.radians(tilt))
    layout = Layout(blade_count=int(ed.number("NumBl")), hub_radius_m=ed.number("HubRad"),
                    shaft_tilt_deg=tilt, cone_deg=-ed.number("PreCone(1)"),
                    overhang_m=over * math.cos(math.radians(tilt)),
                    shaft_height_m=shaft_height, tower_height_m=tower.height_m,
                    hub_height_m=tower.height_m + shaft_height)
    ratio = ed.number("GBRatio")
    drivetrain = Drivetrain(
        gearbox_ratio=ratio, generator_inertia_kgm2=ed.number("GenIner"),
        shaft_stiffness_nm_rad=ed.number("DTTorSpr") if ed.flag("DrTrDOF") else None,
        shaft_damping_nms_rad=ed.number("DTTorDmp") if ed.flag("DrTrDOF") else 0.0)
    notes.append("drivetrain: GBRatio, GenIner (high-speed shaft), DTTorSpr and DTTorDmp "
                 f"(used only with DrTrDOF, here {ed.flag('DrTrDOF')})")
    operation, op_sources = _operation(main, ed, drivetrain, discon, cut_in_m_s, cut_out_m_s,
                                       rated_wind_m_s, notes)
    sources += op_sources
    title = ed.lines[1].strip() if len(ed.lines) > 1 else ""
    defn = TurbineDefinition(
        name=name or Path(fst).stem, description=f"imported from {Path(fst).name}: {title}",
        layout=layout, operation=operation, blade=blade, tower=tower,
        rigid_bodies=_bodies(ed, notes), drivetrain=drivetrain)
    return Imported(defn, notes, sources)


def _operation(main, ed, dt, discon, cut_in, cut_out, rated_wind, notes):
    sources = []
    sd = read_fast_file(main.file("ServoFile")) if main.file("ServoFile") else None
    if sd is not None:
        sources.append(sd.path)
        if discon is None and sd.has("DLL_InFile") and sd.file("DLL_InFile") is not None \
                and sd.file("DLL_InFile").is_file():
            discon = sd.file("DLL_InFile")
    if sd is not None and sd.has("DLL_FileName") and sd.file("DLL_FileName") is not None:
        # the definition has no controller slot: the pointer is recorded, not used
        notes.append(f"controller: ServoDyn names the Bladed-style library "
                     f"{sd.string('DLL_FileName')} (input file {sd.string('DLL_InFile')}); "
                     "not imported (no controller in the definition)")
    gen_eff = sd.number("GenEff") / 100 if sd is not None else 1.0
    env = main if main.has("AirDens") else read_fast_file(main.file("AeroFile"))
    kw = dict(efficiency=gen_eff * ed.number("GBoxEff") / 100, cut_in_wind_m_s=cut_in,
              cut_out_wind_m_s=cut_out, air_density_kg_m3=env.number("AirDens"),
              gravity_m_s2=main.number("Gravity", 9.81))
    if discon is not None:
        dc = read_fast_file(discon)
        sources.append(dc.path)
        n = dt.gearbox_ratio
        kw.update(rated_power_w=dc.number("VS_RtPwr"),
                  rated_rotor_speed_rpm=dc.number("PC_RefSpd") / n * 30 / math.pi,
                  min_rotor_speed_rpm=dc.number("VS_MinOMSpd") / n * 30 / math.pi,
                  fine_pitch_deg=math.degrees(dc.number("PC_FinePit")),
                  optimal_tsr=dc.number("VS_TSRopt"))
        notes.append(f"operation: rated power, rated and minimum speed, fine pitch and optimal "
                     f"tip-speed ratio from {Path(discon).name} (VS_RtPwr, PC_RefSpd, "
                     "VS_MinOMSpd over the gearbox ratio, PC_FinePit, VS_TSRopt)")
    elif sd is not None and int(sd.number("VSContrl")) == 1:
        n = dt.gearbox_ratio
        w = sd.number("VS_RtGnSp") * math.pi / 30
        kw.update(rated_power_w=sd.number("VS_RtTq") * w * gen_eff,
                  rated_rotor_speed_rpm=sd.number("VS_RtGnSp") / n,
                  min_rotor_speed_rpm=0.0)
        notes.append("operation: rated speed and power from ServoDyn's simple variable-speed "
                     "controller (VS_RtGnSp, VS_RtTq); no minimum speed")
    else:
        raise DefinitionError("no operating point: give a ROSCO DISCON.IN (--discon) or a "
                              "ServoDyn file with the simple variable-speed controller",
                              str(main.path), "ServoFile")
    kw["rated_wind_m_s"] = rated_wind if rated_wind is not None else 0.5 * (cut_in + cut_out)
    notes.append(f"operation: cut-in {cut_in:g} m/s and cut-out {cut_out:g} m/s (OpenFAST has "
                 "no such inputs); efficiency = GenEff x GBoxEff")
    try:
        return Operation(**kw), sources
    except DefinitionError as exc:
        raise DefinitionError(str(exc).split(": ", 1)[-1], str(main.path), exc.field,
                              exc.value) from None
