# Generated from gear_sim_ros/model/schema.py by `gear_sim params --yaml`;
# edit the schema, not this file. Use: --ros-args --params-file gear_sim.yaml
/**/gear_node:
  ros__parameters:
    ra1: 0.8  # arithmetic mean roughness Ra of gear 1's tooth surface [um]; a number in [0, 50] um
    ra2: 0.8  # arithmetic mean roughness Ra of gear 2's tooth surface [um]; a number in [0, 50] um
    d1: 1.1  # fractal dimension D of gear 1's tooth surface (1 < D < 2); a number in [1.01, 1.99]
    d2: 1.1  # fractal dimension D of gear 2's tooth surface (1 < D < 2); a number in [1.01, 1.99]
    b0: 0.0  # initial half-backlash b0, in units of the characteristic length b_c [b_c]; a number in [0, 5] b_c
    epsilon: 0.1  # mesh stiffness variation k_har/k_hm; a number in [0, 0.9]
    zeta: 0.1  # damping ratio c_h/(2 m_e w_n); a number in [0, 2]
    fm: 0.2  # mean dimensionless load f_m/(m_e b_c w_n^2); a number in [0, 5]
    fah: 0.05  # dimensionless static transmission error amplitude e_r/b_c; a number in [0, 2]
    omega_h: 0.85  # mesh frequency over natural frequency w_h/w_n; a number in [0.05, 5]
    lambda_wm: 1.5  # W-M characteristic scale coefficient lambda; a number in [1.05, 3]
    wm_terms: 12  # number of W-M terms, k = wm_first_k .. wm_first_k+wm_terms-1; an integer in [1, 30]
    wm_first_k: 1  # first index k of the W-M sum: 1 is the reading the paper's published values support (docs/reproduction.md), 0 is Eq. 5 as printed; an integer in [0, 10]
    wm_scaling: ra_over_rad  # height of each W-M series: ra_over_rad (Eq. 7, xi = Ra/RaD(D): Ra fixes the mean deviation) or ra (xi = Ra, not divided by RaD(D): the height grows with D); one of 'ra_over_rad', 'ra'
    bc_um: 1000.0  # characteristic length b_c in micrometres: Ra enters Eq. 9 as Ra/bc_um [um]; a number in [0.1, 1e+06] um
    backlash_model: double_flank  # how f'_h treats b'_h < 0: double_flank (each flank a unilateral spring), clamp (b'_h floored at 0) or branch_order (the if/else order of Eq. 4); one of 'double_flank', 'clamp', 'branch_order'
    max_step_tau: 0.02  # largest internal RK4 step in nominal time [tau]; a number in [0.0001, 0.2] tau
    natural_frequency_hz: 1000.0  # natural frequency f_n = w_n/(2 pi); tau = 2 pi f_n t [Hz]; a number in [1, 100000] Hz (read-only)
    sample_rate_hz: 20000.0  # output sample rate [Hz]; a number in [10, 1e+06] Hz (read-only)
    publish_rate_hz: 50.0  # blocks published per second [Hz]; a number in [1, 1000] Hz (read-only)
    real_time_factor: 1.0  # simulated seconds per wall-clock second; 0 runs as fast as possible; a number in [0, 1000]
    publish_clock: true  # publish the simulation time on /clock once per block; true or false (read-only)
/**/diagnostics_node:
  ros__parameters:
    window_samples: 16384  # samples in the rolling analysis window (FFT length) [samples]; an integer in [256, 1048576] samples
    update_rate_hz: 10.0  # spectrum, Poincare map and status updates [Hz]; a number in [0.1, 100] Hz (read-only)
    poincare_points: 256  # latest Poincare points published on gear/poincare [points]; an integer in [8, 100000] points
    mesh_phase: 0.0  # mesh phase W tau (mod 2 pi) at which the Poincare section is taken [rad]; a number in [0, 6.28319] rad
