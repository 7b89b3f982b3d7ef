"""Derive the shipped IWT-7.5-164 definition from ``../shared/data/iwt_7p5_164``.

Run from the repository root:  ``python tools/derive_iwt_7p5_164.py [SHARED_DATA_DIR]``.
Writes ``turbines/data/iwt-7.5-164/``. The output is committed; the package never reads
``../shared`` at run time. See ``turbines/data/iwt-7.5-164/PROVENANCE.md`` for what comes from
where.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from turbines.definition import schema
from turbines.definition.frames import FOCUS_TO_BLADE_ROOT
from turbines.definition.tables import write_table

SRC = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT.parent / "shared/data/iwt_7p5_164"
RAW = SRC / "wtuq_raw/use_cases/stability_analysis/reference_data"
EXT = SRC / "extracted/bladed_prj_StabilityAnalysis_12ms"
OUT = ROOT / "turbines/data/iwt-7.5-164"


def becas_matrix(text: str, heading: str) -> np.ndarray:
    """The 6x6 matrix printed after ``heading`` in a BECAS_2D.out file."""
    rows = []
    for line in text[text.index(heading) + len(heading):].splitlines():
        parts = line.split()
        if len(parts) == 6:
            rows.append([float(p) for p in parts])
            if len(rows) == 6:
                return np.array(rows)
        elif rows:
            break
    raise ValueError(f"matrix '{heading}' not found")


def becas_scalar(text: str, name: str) -> float:
    return float(re.search(rf"{name}=\s*([-+0-9.eE]+)", text).group(1))


def original_blade() -> tuple[pd.DataFrame, pd.DataFrame]:
    """Structure and 6x6 matrices of the original blade from the 83 BECAS sections (c2 system)."""
    summary = pd.read_csv(SRC / "extracted/becas_c2_summary.csv")
    rows, mats = [], []
    for station, r in zip(summary["station"], summary["r_m(from_st_file)"]):
        text = (RAW / f"BECAS/reference_blade/c2_coordinate_system/BL_{station:03d}_BCS/"
                "BECAS_2D.out").read_text()
        k_ref = becas_matrix(text, "Stiffness matrix w.r.t. to the cross section reference point")
        m_ref = becas_matrix(text, "Mass matrix w.r.t. to the cross section reference point")
        k_sc = becas_matrix(text, "Stiffness matrix with respect to shear center:")
        k_ecp = becas_matrix(
            text, "Stiffness matrix at the elastic center rotated along principle axis:")
        m_cg = becas_matrix(text, "Mass matrix with respect to mass center")
        alpha = float(re.findall(r"alpha_p=\s*([-+0-9.eE]+)o", text)[1])  # w.r.t. elastic centre
        mass = becas_scalar(text, "Mass")
        xe, ye = becas_scalar(text, "ElasticX"), becas_scalar(text, "ElasticY")
        xm, ym = becas_scalar(text, "MassX"), becas_scalar(text, "MassY")
        # radii of gyration about the principal axes through the elastic centre (HAWC2 ri_x, ri_y)
        dx, dy = xm - xe, ym - ye
        i_ec = m_cg[3:5, 3:5] + mass * np.array([[dy * dy, -dx * dy], [-dx * dy, dx * dx]])
        c, s = np.cos(np.radians(alpha)), np.sin(np.radians(alpha))
        rot = np.array([[c, s], [-s, c]])
        i_p = rot @ i_ec @ rot.T
        rows.append({
            "r_m": r, "mass_kg_m": mass, "ea_n": k_ecp[2, 2],
            "ei_flap_nm2": k_ecp[3, 3], "ei_edge_nm2": k_ecp[4, 4], "gj_nm2": k_sc[5, 5],
            "ga_flap_n": k_ref[1, 1], "ga_edge_n": k_ref[0, 0], "principal_axis_deg": alpha,
            "x_e_m": xe, "y_e_m": ye,
            "x_s_m": becas_scalar(text, "ShearX"), "y_s_m": becas_scalar(text, "ShearY"),
            "x_m_m": xm, "y_m_m": ym,
            "ri_x_m": np.sqrt(i_p[0, 0] / mass), "ri_y_m": np.sqrt(i_p[1, 1] / mass),
        })
        entry = {"r_m": r}
        for i in range(6):
            for j in range(i, 6):
                entry[f"k{i + 1}{j + 1}"] = k_ref[i, j]
                entry[f"m{i + 1}{j + 1}"] = m_ref[i, j]
        mats.append(entry)
    structure, matrices = pd.DataFrame(rows), pd.DataFrame(mats)
    matrices = matrices[schema.BLADE_MATRICES.names]
    return _with_root(structure), _with_root(matrices)


def _with_root(df: pd.DataFrame) -> pd.DataFrame:
    """Prepend r = 0 as a copy of the first section (r = 0.1 m), as the report's HAWC2 set does."""
    first = df.iloc[[0]].copy()
    first["r_m"] = 0.0
    return pd.concat([first, df], ignore_index=True)


def reduced_blade() -> pd.DataFrame:
    """Reduced-stiffness blade (30 % flap, 70 % edge, 30 % torsion) from its HAWC2 st file."""
    st = np.loadtxt(RAW / "BECAS/reference_blade_reduced_stiffness/BECAS2HAWC2_30_30_70_st_HV.dat",
                    skiprows=7, max_rows=83)
    (arc, m, xcg, ycg, rix, riy, xsc, ysc, e, g, ix, iy, it, kx, ky, a, theta,
     xec, yec) = st.T
    df = pd.DataFrame({
        "r_m": arc, "mass_kg_m": m, "ea_n": e * a, "ei_flap_nm2": e * ix, "ei_edge_nm2": e * iy,
        "gj_nm2": g * it, "ga_flap_n": ky * g * a, "ga_edge_n": kx * g * a,
        "principal_axis_deg": theta, "x_e_m": xec, "y_e_m": yec, "x_s_m": xsc, "y_s_m": ysc,
        "x_m_m": xcg, "y_m_m": ycg, "ri_x_m": rix, "ri_y_m": riy})
    return _with_root(df)


def geometry() -> pd.DataFrame:
    """Blade geometry at the 75 FOCUS stations along the pitch axis."""
    raw = pd.read_csv(RAW / "BECAS/FOCUS_geometry.csv", skipinitialspace=True)
    raw.columns = [c.strip() for c in raw.columns]
    def pts(name):
        p = np.column_stack([raw[f"{name}(x)"], raw[f"{name}(y)"], np.zeros(len(raw))])
        return p @ FOCUS_TO_BLADE_ROOT.T          # -> blade-root (x_b, y_b) in the section plane
    le, te, ta = pts("LE"), pts("TE"), pts("TA")
    chord = np.linalg.norm(le - te, axis=1)
    x_pa = np.linalg.norm(le - ta, axis=1) / chord
    bladed = pd.read_csv(EXT / "blade_bladed.csv").drop_duplicates("RJ")
    # relative thickness: Bladed BTHICK is given along the pitch axis projection RJ
    thickness = np.interp(raw["z"], bladed["RJ"], bladed["BTHICK"])
    return pd.DataFrame({
        "z_m": raw["z"], "chord_m": chord, "twist_deg": raw["theta"],
        "rel_thickness_pct": thickness, "x_pa": x_pa,
        "prebend_m": ta[:, 1], "presweep_m": ta[:, 0], "arc_m": raw["R"]})


def tower() -> pd.DataFrame:
    t = pd.read_csv(EXT / "tower_bladed.csv")
    density = {"steel": 7850.0, "concrete": 2500.0}
    young = {"steel": 2.1e11, "concrete": 3.43e10}
    area = t["TOWM_kg_per_m"] / t["MATERIAL"].map(density)
    return pd.DataFrame({
        "height_m": t["TJ_height_m"], "diameter_m": t["TDIAM_m"],
        "wall_thickness_m": t["WALLTHICK_mm"] / 1000.0, "mass_kg_m": t["TOWM_kg_per_m"],
        "ea_n": area * t["MATERIAL"].map(young), "ei_nm2": t["EITOW_Nm2"],
        "gj_nm2": t["GJTOW_Nm2"], "ga_n": t["KGATOW_N"], "polar_inertia_kg_m": t["PINERT_kgm"],
        "material": t["MATERIAL"]})


def polars() -> pd.DataFrame:
    index = pd.read_csv(EXT / "polars/index.csv")
    rows = []
    for _, row in index.iterrows():
        table = pd.read_csv(EXT / f"polars/{row['name']}.csv")
        write_table(table, OUT / "polars" / f"{row['name']}.csv", schema.POLAR,
                    header=f"IWT-7.5-164 blended station polar set {row['setnb']}, "
                           f"t/c {row['thickness_pct']} %")
        rows.append({"name": row["name"], "file": f"{row['name']}.csv",
                     "rel_thickness_pct": row["thickness_pct"], "reynolds": 0.0})
    return pd.DataFrame(rows)


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    structure, matrices = original_blade()
    note = "IWT-7.5-164 {}; derived by tools/derive_iwt_7p5_164.py, see PROVENANCE.md"
    write_table(structure, OUT / "blade/structure.csv", schema.BLADE_STRUCTURE,
                note.format("original blade structure (83 BECAS sections + root copy)"))
    write_table(matrices, OUT / "blade/matrices.csv", schema.BLADE_MATRICES,
                note.format("original blade 6x6 BECAS matrices at half chord"))
    write_table(reduced_blade(), OUT / "blade/structure_reduced_stiffness.csv",
                schema.BLADE_STRUCTURE,
                note.format("reduced-stiffness blade (30 % flap, 70 % edge, 30 % torsion)"))
    write_table(geometry(), OUT / "blade/geometry.csv", schema.BLADE_GEOMETRY,
                note.format("blade geometry along the pitch axis (75 FOCUS stations)"))
    write_table(polars(), OUT / "polars/index.csv", schema.POLAR_INDEX,
                note.format("72 blended station polars; geometry t/c selects by interpolation"))
    write_table(tower(), OUT / "tower/sections.csv", schema.TOWER,
                note.format("onshore tower, concrete 0-66 m, steel 66-116 m"))
    (OUT / "turbine.yaml").write_text(TURBINE_YAML)
    print(f"wrote {OUT}")


TURBINE_YAML = """\
# IWT-7.5-164 (Fraunhofer IWES 7.5 MW reference turbine), onshore. SI units; frames and signs as in
# the report (seed 000, section 2) and turbines/frames.py. Provenance: PROVENANCE.md.
format_version: 1
name: iwt-7.5-164
kind: hawt
description: >-
  IWES IWT-7.5-164 7.5 MW upwind direct-drive HAWT (Rev 4 report), onshore concrete/steel tower,
  original blade from 83 BECAS sections.
layout:
  blade_count: 3
  hub_radius_m: 2.0            # Table 3-1 R_H
  shaft_tilt_deg: 5.0          # Table 3-1 (the Bladed stability project uses 0)
  cone_deg: 2.0                # Table 3-1, upwind
  overhang_m: 6.18             # Table 3-3: hub x_t = -6.2 cos(tilt)
  shaft_height_m: 4.0          # Table 3-3: hub z_t = 4
  tower_height_m: 116.0        # Table 3-9
  hub_height_m: 120.0          # Table 3-9
operation:
  rated_power_w: 7542000.0     # Table 3-1, generator electrical power incl. losses
  rated_rotor_speed_rpm: 10.0
  min_rotor_speed_rpm: 5.0
  cut_in_wind_m_s: 3.0
  rated_wind_m_s: 11.7
  cut_out_wind_m_s: 25.0
  efficiency: 0.95             # Table 3-1 total efficiency
  air_density_kg_m3: 1.225
  gravity_m_s2: 9.81           # the Bladed stability project sets 0; the report has gravity
blade:
  structure: blade/structure.csv
  geometry: blade/geometry.csv
  matrices: blade/matrices.csv
  polars: polars/index.csv
tower:
  sections: tower/sections.csv
  materials:
    steel: {density_kg_m3: 7850.0, youngs_modulus_pa: 2.1e+11, shear_modulus_pa: 8.1e+10}
    concrete: {density_kg_m3: 2500.0, youngs_modulus_pa: 3.43e+10, shear_modulus_pa: 1.43e+10}
rigid_bodies:
  nacelle:
    description: main bearings, main frame, housing, yaw system (Tables 3-2, 3-3, 3-4)
    frame: tower_top
    mass_kg: 250000.0
    cg_m: [1.5, 0.0, 3.05]
    inertia_kgm2: [2.48e+6, 7.05e+6, 7.19e+6]   # roll (x), nod (y), yaw (z) at the CG
  hub:
    description: hub casting, pitch bearings and system, spinner; perpendicular inertias are not
      given in Table 3-4 and are assumed equal to the shaft-axis inertia
    frame: shaft
    mass_kg: 104000.0
    cg_m: [0.0, 0.0, 0.0]
    inertia_kgm2: [3.74e+5, 3.74e+5, 3.74e+5]
  generator_rotor:
    description: direct-drive generator rotor, on the rotor DOF; CG on the tower axis (Table 3-3)
    frame: shaft
    mass_kg: 60300.0
    cg_m: [6.2, 0.0, 0.0]
    inertia_kgm2: [5.22e+5, 3.06e+5, 3.06e+5]
  generator_stator:
    description: generator stator, fixed to the nacelle
    frame: shaft
    mass_kg: 29700.0
    cg_m: [6.2, 0.0, 0.0]
    inertia_kgm2: [2.57e+5, 1.51e+5, 1.51e+5]
variants:
  reduced-stiffness:
    description: >-
      wtuq stability-study blade (the blade of the Bladed projects): 30 % flap, 70 % edge and
      30 % torsion stiffness of the original; mass unchanged.
    blade:
      structure: blade/structure_reduced_stiffness.csv
"""

if __name__ == "__main__":
    main()
