# IWT-7.5-164, steady sheared wind with live BEM, cms blades and tower, 60 s
name: iwt-steady
turbine: {name: iwt-7.5-164}
structure:
  blade: {model: cms}
  tower: {model: cms}
drive: {mode: imposed, speed_rpm: 10.0, pitch_deg: 0.96}
wind: {kind: shear, speed_m_s: 11.0, shear_exponent: 0.2}
aero: {model: bem, inflow: oye}
outputs:
  dt_s: 0.04                     # a whole multiple of time_step_s
  channels: [rotorSpeed, aeroPower, rotorThrust, tipDeflection_y_1, towerTop_displacement_x]
duration_s: 60.0
time_step_s: 0.02
