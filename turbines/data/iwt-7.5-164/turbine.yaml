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
