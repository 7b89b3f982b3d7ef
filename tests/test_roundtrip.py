"""Definitions written to files and read back are identical; user definitions load by path."""
import json
import textwrap

import pytest
from conftest import MINI

from loads.cli import main
from turbines import load_turbine, save_turbine


@pytest.mark.parametrize("variant", [None, "reduced-stiffness"])
def test_iwt_round_trip(tmp_path, variant):
    original = load_turbine("iwt-7.5-164", variant)
    save_turbine(original, tmp_path / "a")
    again = load_turbine(tmp_path / "a")
    assert again == original
    # a second write produces byte-identical files
    save_turbine(again, tmp_path / "b")
    for f in (tmp_path / "a").rglob("*.*"):
        assert (tmp_path / "b" / f.relative_to(tmp_path / "a")).read_bytes() == f.read_bytes()


def test_round_trip_detects_a_change(tmp_path):
    original = load_turbine("iwt-7.5-164")
    save_turbine(original, tmp_path)
    f = tmp_path / "blade/structure.csv"
    f.write_text(f.read_text().replace("2956.09620685", "2956.0962069", 1))
    assert load_turbine(tmp_path) != original


def test_worked_example_loads_by_path(capsys):
    assert main(["info", str(MINI), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    # hand calculation: m(r) = 60 - 4 r on 0..10 m
    assert info["blade_mass_kg"] == pytest.approx(400.0)
    assert info["blade_first_mass_moment_kgm"] == pytest.approx(30 * 100 - 4 * 1000 / 3)
    assert info["rna_mass_kg"] == pytest.approx(2000 + 500 + 3 * 400)
    assert info["rotor_diameter_m"] == pytest.approx(21.0)


def test_hand_written_definition_in_tmp(tmp_path, capsys):
    """A definition typed from the format documentation, with a variant."""
    for sub in ("b", "p", "t"):
        (tmp_path / sub).mkdir()
    (tmp_path / "turbine.yaml").write_text(textwrap.dedent("""\
        name: tiny
        layout: {blade_count: 2, hub_radius_m: 0.2, shaft_tilt_deg: 0.0, cone_deg: 0.0,
                 overhang_m: 0.5, shaft_height_m: 0.3, tower_height_m: 5.0, hub_height_m: 5.3}
        operation: {rated_power_w: 1000.0, rated_rotor_speed_rpm: 200.0, min_rotor_speed_rpm: 0.0,
                    cut_in_wind_m_s: 3.0, rated_wind_m_s: 10.0, cut_out_wind_m_s: 20.0,
                    efficiency: 0.8}
        blade: {structure: b/s.csv, geometry: b/g.csv, polars: p/i.csv}
        tower:
          sections: t/s.csv
          materials: {alu: {density_kg_m3: 2700.0, youngs_modulus_pa: 7.0e+10,
                            shear_modulus_pa: 2.6e+10}}
        rigid_bodies:
          hub: {frame: shaft, mass_kg: 5.0, cg_m: [0, 0, 0], inertia_kgm2: [0.1, 0.1, 0.1]}
        variants:
          heavy-hub:
            rigid_bodies: {hub: {mass_kg: 10.0}}
        """))
    (tmp_path / "b/s.csv").write_text(
        "r_m,mass_kg_m,ea_n,ei_flap_nm2,ei_edge_nm2,gj_nm2,ga_flap_n,ga_edge_n,"
        "principal_axis_deg,x_e_m,y_e_m,x_s_m,y_s_m,x_m_m,y_m_m,ri_x_m,ri_y_m\n"
        "0,2,1e7,1e3,2e3,5e2,1e6,1e6,0,0,0,0,0,0,0,0.01,0.02\n"
        "1,2,1e7,1e3,2e3,5e2,1e6,1e6,0,0,0,0,0,0,0,0.01,0.02\n")
    (tmp_path / "b/g.csv").write_text("z_m,chord_m,twist_deg,rel_thickness_pct,x_pa\n"
                                      "0,0.1,5,20,0.25\n1,0.05,0,15,0.25\n")
    (tmp_path / "p/i.csv").write_text("name,file,rel_thickness_pct\nflat,f.csv,15\n")
    (tmp_path / "p/f.csv").write_text("alpha_deg,cl,cd\n-180,0,0.02\n0,0,0.01\n180,0,0.02\n")
    (tmp_path / "t/s.csv").write_text(
        "height_m,diameter_m,wall_thickness_m,mass_kg_m,ea_n,ei_nm2,gj_nm2,ga_n,"
        "polar_inertia_kg_m,material\n0,0.2,0.005,8.3,2e8,1e6,8e5,5e7,0.08,alu\n"
        "5,0.2,0.005,8.3,2e8,1e6,8e5,5e7,0.08,alu\n")
    assert main(["info", str(tmp_path), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["blade_mass_kg"] == pytest.approx(2.0)
    assert info["rna_mass_kg"] == pytest.approx(5 + 2 * 2)
    assert info["tower_mass_kg"] == pytest.approx(5 * 8.3)
    heavy = load_turbine(tmp_path, "heavy-hub")
    assert heavy.rna_mass_kg == pytest.approx(10 + 2 * 2)
    assert heavy.blade.polars[0].table["cm"].tolist() == [0.0, 0.0, 0.0]   # optional column
