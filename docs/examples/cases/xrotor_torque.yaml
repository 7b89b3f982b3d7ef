# X-Rotor, D2.6 imposed-rotation torque extraction, rigid versus cms blades
name: xrotor-d26
turbine: xrotor
blade_model: cms
wind: {kind: uniform, speed_m_s: 12.5}
rotor: {mode: imposed, omega_rad_s: 0.83}
duration_s: 300.0          # not used by the procedure (it runs until periodic)
time_step_s: 0.04
aero: {model: tabulated}   # generated from the streamtube model; or table: loads.csv
procedure: rigid-vs-flexible
