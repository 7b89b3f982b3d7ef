# IWT-7.5-164, steady wind with live BEM, cms blades and tower, 60 s
name: iwt-steady
turbine: iwt-7.5-164
blade_model: cms
tower_model: cms
wind: {kind: shear, speed_m_s: 11.0, exponent: 0.2}
rotor: {mode: imposed, speed_rpm: 10.0}
pitch_deg: 0.96
duration_s: 60.0
time_step_s: 0.02
output_dt_s: 0.05
aero: {model: bem, inflow: oye}
channels: [rotorSpeed, aeroPower, rotorThrust, tipDeflection_y_1, towerTop_displacement_x]
