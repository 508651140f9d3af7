# The virtual CWRU rig over the nuisances a real rig varies (docs/datasets.md,
# bench/bench_sim2real.py): 2 s records at 12 kHz of the cwru_rig preset, each healthy or
# with one drive-end bearing fault (inner race, ball, outer race at 3, 6 or 12 o'clock)
# of 0.15-0.75 mm, at any load of the slip line, with the resonances, damping, path gain,
# noise floor and mounting drawn around the preset's (the housing's two modes each), and
# the two ball behaviours the model is least sure of: how unequal the balls are and how
# wide the band a ball's defect must lie on to strike; and how alike the impacts are
# (bearing_impact_scatter, log-sd 0-0.6: the real 21-mil outer races' kurtosis of 21-35
# reads as 0.5-0.7 on the realism table, the 7-mil ones' 7.6 as about 0.25).
units: 2000
seed: 33
duration_s: 2.0
channels: [acceleration, shaft1_speed]
parameters:
  preset: {value: cwru_rig}
  input_speed_rpm: {uniform: [1725, 1799]}
  bearing1_fault: {choice: [none, inner, ball, outer]}
  bearing1_defect_mm: {uniform: [0.15, 0.75]}
  bearing1_defect_angle_deg: {choice: [0.0, 90.0, 180.0]}
  bearing_housing_frequency_hz: {uniform: [2600, 4000]}
  bearing_housing_damping: {uniform: [0.01, 0.06]}
  bearing_housing_horizontal_frequency_hz: {uniform: [2300, 3300]}
  bearing_housing_horizontal_gain: {uniform: [0.5, 2.0]}
  bearing_load_zone_factor: {uniform: [0.6, 3.0]}
  bearing_cage_modulation: {uniform: [0.0, 0.14]}
  bearing_ball_track_mm: {uniform: [0.3, 3.0]}
  bearing_impact_scatter: {uniform: [0.0, 0.6]}
  bearing_slip: {uniform: [0.005, 0.02]}
  casing_gain_m_s2_per_n: {lognormal: [-0.69, 0.5], clip: [0.05, 5.0]}
  accel_mount_frequency_hz: {uniform: [3500, 7000]}
  accel_mount_damping: {uniform: [0.05, 0.3]}
  accel_noise_density: {lognormal: [-5.5, 0.6], clip: [0.0005, 0.05]}
  bearing1_wear_n: {uniform: [0.02, 0.2]}
  bearing1b_wear_n: {uniform: [0.02, 0.2]}
  shaft1_rotor_mass_kg: {uniform: [4.0, 10.0]}
