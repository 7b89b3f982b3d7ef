# X-Rotor wind sweep with rigid and cms blades, 60 s each at 0.83 rad/s (flexrotor batch)
name: xrotor-sweep
turbine: {name: xrotor}
drive: {mode: imposed, omega_rad_s: 0.83, ramp_s: 10.0}
aero: {model: tabulated}
duration_s: 60.0
time_step_s: 0.04
sweep:
  wind.speed_m_s: [8.0, 10.0, 12.5, 15.0]
  structure.blade.model: [rigid, cms]
