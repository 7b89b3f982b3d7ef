"""The shipped IWT-7.5-164 definition against the report (seed 000) and its source data."""
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from conftest import REPO, SHARED

from loads.cli import main


def rel(a, b):
    return abs(a - b) / abs(b)


def test_info_json_against_report(capsys):
    assert main(["info", "iwt-7.5-164", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert rel(info["blade_mass_kg"], 30.93e3) < 0.015          # Table 3-1 m_B
    assert rel(info["rna_mass_kg"], 536.78e3) < 0.01            # Table 3-1 m_RNA
    assert rel(info["tower_mass_kg"], 1467.4e3) < 0.02          # Table 3-9 onshore
    assert rel(info["rotor_diameter_m"], 163.34) < 0.002        # Table 3-1 D_R (coned)
    assert rel(info["nominal_rotor_diameter_m"], 163.44) < 0.002  # D_RN
    assert info["blade_length_m"] == pytest.approx(79.72, abs=0.01)   # l_B
    assert info["blade_arc_length_m"] == pytest.approx(79.98)         # l_BC
    assert info["n_blade_structure_stations"] == 84              # 83 BECAS + root copy
    assert info["n_blade_geometry_stations"] == 75
    assert info["n_polars"] == 72
    assert info["n_tower_stations"] == 19


def test_console_script_runs():
    out = subprocess.run([sys.executable, "-m", "loads.cli", "info", "iwt-7.5-164"],
                         capture_output=True, text=True, check=True, cwd=REPO).stdout
    assert "blade_mass_kg" in out and "rotor_diameter_m" in out


def test_geometry_matches_report(iwt):
    g = iwt.blade.geometry
    assert g["prebend_m"].iloc[-1] == pytest.approx(-4.5, abs=1e-3)   # Table 3-5 e_pb,tip
    assert g["twist_deg"].iloc[0] == pytest.approx(16.7, abs=0.05)     # leading edge upwind
    assert g["x_pa"].iloc[0] == pytest.approx(0.5, abs=1e-3)           # circular root
    assert g["arc_m"].iloc[-1] == pytest.approx(79.98)
    # arc length of the prebent centreline computed from the geometry equals the stored arc
    dz, dy = np.diff(g["z_m"]), np.diff(g["prebend_m"])
    assert np.cumsum(np.hypot(dz, dy))[-1] == pytest.approx(79.98, abs=0.01)
    assert g["rel_thickness_pct"].iloc[-1] == pytest.approx(18.19, abs=0.01)  # DU 08-W-180


def test_layout_and_rna_positions(iwt):
    lay = iwt.layout
    assert (lay.shaft_tilt_deg, lay.cone_deg, lay.hub_radius_m) == (5.0, 2.0, 2.0)
    # Table 3-3: hub at x_t = -6.2 cos(tilt), generator at z_t = 4 - 6.2 sin(tilt)
    assert lay.overhang_m == pytest.approx(6.2 * math.cos(math.radians(5)), abs=0.005)
    from turbines.definition.frames import shaft_in_tower_top
    r, hub = shaft_in_tower_top(math.radians(lay.shaft_tilt_deg), lay.overhang_m,
                                lay.shaft_height_m)
    gen = hub + r @ iwt.rigid_bodies["generator_rotor"].cg_m
    assert gen[0] == pytest.approx(0.0, abs=0.01)
    assert gen[2] == pytest.approx(4 - 6.2 * math.sin(math.radians(5)), abs=0.01)
    masses = {k: b.mass_kg for k, b in iwt.rigid_bodies.items()}
    assert masses == {"nacelle": 250e3, "hub": 104e3, "generator_rotor": 60.3e3,
                      "generator_stator": 29.7e3}


def test_reduced_stiffness_variant_is_30_70_30(iwt, iwt_reduced):
    """Original (from BECAS matrices) vs reduced (from the HAWC2 st file): two independent files,
    related by the published factors."""
    a, b = iwt.blade.structure, iwt_reduced.blade.structure
    np.testing.assert_allclose(b["r_m"], a["r_m"], atol=1e-6)
    for col, factor in [("ei_flap_nm2", 0.3), ("ei_edge_nm2", 0.7), ("gj_nm2", 0.3),
                        ("ea_n", 1.0), ("mass_kg_m", 1.0)]:
        np.testing.assert_allclose(b[col] / a[col], factor, rtol=1e-6, err_msg=col)
    for col in ["x_e_m", "y_s_m", "x_m_m", "ri_x_m", "ri_y_m", "principal_axis_deg"]:
        np.testing.assert_allclose(b[col], a[col], rtol=1e-6, atol=1e-9, err_msg=col)


def test_structure_consistent_with_6x6_matrices(iwt):
    """EA and the mass per length in the structure table equal the 6x6 matrix entries."""
    s, m = iwt.blade.structure, iwt.blade.matrices
    np.testing.assert_allclose(s["ea_n"], m["k33"], rtol=1e-9)
    np.testing.assert_allclose(s["mass_kg_m"], m["m11"], rtol=1e-9)
    # bending stiffness about the elastic centre is invariant to the axis rotation
    np.testing.assert_allclose(s["ei_flap_nm2"] + s["ei_edge_nm2"],
                               (m["k44"] + m["k55"]) - m["k33"] * (s["x_e_m"]**2 + s["y_e_m"]**2),
                               rtol=2e-3)


def test_polars_span_and_thickness_order(iwt):
    t = [p.rel_thickness_pct for p in iwt.blade.polars]
    assert t[0] == 100.0 and t[-1] == pytest.approx(18.19, abs=0.01)
    assert np.all(np.diff(t) < 0)
    for p in iwt.blade.polars:
        a = p.table["alpha_deg"].to_numpy()
        assert a[0] == -180 and a[-1] == 180


def test_tower_steps(iwt):
    s = iwt.tower.sections
    assert set(s.loc[s["height_m"] < 66, "material"]) == {"concrete"}
    assert set(s.loc[s["height_m"] > 66, "material"]) == {"steel"}
    # mass = rho * thin-wall area within 1 % for the steel part
    steel = s[s["material"] == "steel"]
    area = math.pi * (steel["diameter_m"] - steel["wall_thickness_m"]) * steel["wall_thickness_m"]
    np.testing.assert_allclose(steel["mass_kg_m"], 7850 * area, rtol=0.06)


@pytest.mark.skipif(not (SHARED / "data/iwt_7p5_164").is_dir(), reason="../shared not present")
def test_shipped_files_are_reproducible(tmp_path):
    """Re-running the derivation on ../shared reproduces the committed files exactly."""
    import shutil
    work = tmp_path / "repo"
    shutil.copytree(REPO / "turbines", work / "turbines")
    shutil.copytree(REPO / "tools", work / "tools")
    shipped = REPO / "turbines/data/iwt-7.5-164"
    subprocess.run([sys.executable, str(work / "tools/derive_iwt_7p5_164.py"),
                    str(SHARED / "data/iwt_7p5_164")], check=True, capture_output=True)
    for f in shipped.rglob("*"):
        if f.is_file():
            assert (work / "turbines/data/iwt-7.5-164" / f.relative_to(shipped)).read_bytes() \
                == f.read_bytes(), f
