# X-Rotor, D2.6 imposed-rotation torque extraction, rigid versus cms blades
name: xrotor-d26
turbine: {name: xrotor}
structure: {blade: {model: cms}}
drive: {mode: imposed, omega_rad_s: 0.83} 
wind: {kind: uniform, speed_m_s: 12.5}
aero: {model: tabulated}   # generated from the streamtube model; or table: loads.csv
procedure: {kind: rigid-vs-flexible, compare_models: [rigid]}
time_step_s: 0.04
