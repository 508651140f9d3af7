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
    fm: 0.2  # mean dimensionless load f_m/(m_e b_c w_n^2); sets input_torque_nm; a number in [0, 5]
    fah: 0.05  # dimensionless static transmission error amplitude e_r/b_c; sets ste_amplitude_um; a number in [0, 2]
    omega_h: 0.85  # mesh frequency over natural frequency w_h/w_n; sets input_speed_rpm; a number in [0.05, 5]
    ramp_s: 0.0  # a live change of speed (omega_h, input_speed_rpm) or load (fm, input_torque_nm) ramps linearly over this much simulated time; 0 steps it [s]; a number in [0, 36000] s
    preset: paper  # a named gearbox (gear_sim_ros/model/presets.py, docs/presets.md) whose values apply under every other parameter given at start; one of 'paper', 'kahraman_singh', 'industrial', 'phm09_two_stage', 'cwru_rig' (read-only)
    stages: 1  # parallel-axis stages in series (gear_sim_ros/model/stages.py): stage 1 is teeth1/teeth2 ..., stage s > 1 has stage<s>_<name>; each stage's speed and torque follow from the stage before through its tooth ratio; 0: a machine without a mesh (shaft 1 on its two bearings, as a motor is); an integer in [0, 3] (read-only)
    configure_by: dimensionless  # which member of each coupled pair holds when the gearbox changes, and where f_n comes from: dimensionless (omega_h, fm, fah and natural_frequency_hz as given) or physical (input_speed_rpm, input_torque_nm, ste_amplitude_um; f_n from mesh_stiffness_n_per_m and the inertias); one of 'dimensionless', 'physical' (read-only)
    teeth1: 16  # tooth count z1 of gear 1 (input, driving); an integer in [6, 1000] (read-only)
    teeth2: 16  # tooth count z2 of gear 2 (output); an integer in [6, 1000] (read-only)
    base_radius1_m: 0.05  # base circle radius r_b1 of gear 1 [m]; a number in [0.001, 2] m (read-only)
    base_radius2_m: 0.05  # base circle radius r_b2 of gear 2 (r_b1/r_b2 = z1/z2) [m]; a number in [0.001, 2] m (read-only)
    inertia1_kgm2: 0.00115  # polar moment of inertia I1 of gear 1 (configure_by physical) [kg m^2]; a number in [1e-08, 10000] kg m^2 (read-only)
    inertia2_kgm2: 0.00115  # polar moment of inertia I2 of gear 2 (configure_by physical) [kg m^2]; a number in [1e-08, 10000] kg m^2 (read-only)
    mesh_stiffness_n_per_m: 380000000.0  # mean mesh stiffness k_hm (its variation is epsilon) [N/m]; a number in [100000, 1e+11] N/m (read-only)
    # derived when configure_by = dimensionless: input_speed_rpm: 3187.4999999999995  # speed n1 of the input shaft (gear 1); sets omega_h = z1 (2 pi n1/60)/w_n [rpm]; a number in [0, 1e+07] rpm
    # derived when configure_by = dimensionless: input_torque_nm: 3800.0  # input torque T1; sets fm = (T1/r_b1)/(k_hm b_c) [N m]; a number in [0, 1e+13] N m
    # derived when configure_by = dimensionless: ste_amplitude_um: 50.0  # static transmission error amplitude e_r; sets fah = e_r/b_c [um]; a number in [0, 1e+07] um
    lambda_wm: 1.5  # W-M characteristic scale coefficient lambda; a number in [1.05, 3]
    wm_terms: 12  # number of W-M terms, k = wm_first_k .. wm_first_k+wm_terms-1; an integer in [1, 30]
    wm_first_k: 1  # first index k of the W-M sum: 1 is the reading the paper's published values support (docs/reproduction.md), 0 is Eq. 5 as printed; an integer in [0, 10]
    wm_scaling: ra_over_rad  # height of each W-M series: ra_over_rad (Eq. 7, xi = Ra/RaD(D): Ra fixes the mean deviation) or ra (xi = Ra, not divided by RaD(D): the height grows with D); one of 'ra_over_rad', 'ra'
    bc_um: 1000.0  # characteristic length b_c in micrometres: Ra enters Eq. 9 as Ra/bc_um [um]; a number in [0.1, 1e+06] um
    backlash_model: double_flank  # how f'_h treats b'_h < 0: double_flank (each flank a unilateral spring), clamp (b'_h floored at 0) or branch_order (the if/else order of Eq. 4); one of 'double_flank', 'clamp', 'branch_order'
    wm_argument: position  # what the W-M series runs along: position (each gear's rotation angle, so the surface passes faster at higher speed and repeats once per revolution) or time (the paper's reading: nominal time tau, whatever the speed); one of 'position', 'time'
    wm_reference_omega_h: 0.85  # omega_h at which the position reading passes the surface as fast as the time reading (the paper's sets run at 0.85); a number in [0.05, 5]
    max_step_tau: 0.02  # largest internal RK4 step in nominal time [tau]; a number in [0.0001, 0.2] tau
    crack1_tooth: 0  # tooth of gear 1 with a root crack (0 .. teeth1-1; tooth 0 meshes in the first cycle); an integer in [0, 999]
    crack1_severity: 0.0  # fraction of that tooth's mesh stiffness lost at mid-cycle by the crack; 0: healthy; a number in [0, 1]
    chip1_tooth: 0  # tooth of gear 1 that is chipped or missing; an integer in [0, 999]
    chip1_fraction: 0.0  # fraction of that tooth's mesh cycle over which it carries no load (1: a missing tooth); 0: healthy; a number in [0, 1]
    spall1_tooth: 0  # tooth of gear 1 with a spall (pitting); an integer in [0, 999]
    spall1_depth_um: 0.0  # depth of the spall: a profile deviation on that tooth's flank; 0: healthy [um]; a number in [0, 1000] um
    spall1_width: 0.3  # fraction of the tooth's mesh cycle the spall spans; a number in [0.05, 1]
    crack2_tooth: 0  # tooth of gear 2 with a root crack (0 .. teeth2-1; tooth 0 meshes in the first cycle); an integer in [0, 999]
    crack2_severity: 0.0  # fraction of that tooth's mesh stiffness lost at mid-cycle by the crack; 0: healthy; a number in [0, 1]
    chip2_tooth: 0  # tooth of gear 2 that is chipped or missing; an integer in [0, 999]
    chip2_fraction: 0.0  # fraction of that tooth's mesh cycle over which it carries no load (1: a missing tooth); 0: healthy; a number in [0, 1]
    spall2_tooth: 0  # tooth of gear 2 with a spall (pitting); an integer in [0, 999]
    spall2_depth_um: 0.0  # depth of the spall: a profile deviation on that tooth's flank; 0: healthy [um]; a number in [0, 1000] um
    spall2_width: 0.3  # fraction of the tooth's mesh cycle the spall spans; a number in [0.05, 1]
    bearing1_fault: none  # localized fault of shaft 1's bearing (its input-side support): none, outer (race), inner (race), ball (a rolling element) or cage; one of 'none', 'outer', 'inner', 'ball', 'cage'
    bearing1_impulse_ns: 0.0  # impulse of each impact of bearing 1's fault (at the centre of the load zone); 0: healthy [N s]; a number in [0, 100] N s
    bearing1_defect_mm: 0.0  # width of bearing 1's localized defect along the rolling direction; each impact then follows from it, the load and the speed (model/bearings.py defect_impulse) instead of impulse_ns; 0: impulse_ns sizes it [mm]; a number in [0, 20] mm
    bearing1_defect_angle_deg: 0.0  # where bearing 1's defect sits from the centre of the load zone: an outer-race defect stays there (0 as CWRU's @6, 90 as @3, 180 as @12), an inner race's or a ball's starts there [deg]; a number in [0, 360] deg
    bearing1_wear_n: 0.0  # distributed wear of shaft 1's bearing (its input-side support): RMS of the broadband force it adds, at 1000 rpm of its shaft (in proportion to the speed); 0: unworn [N]; a number in [0, 100000] N
    bearing1_elements: 9  # rolling elements of shaft 1's bearing (its input-side support); an integer in [3, 100] (read-only)
    bearing1_element_diameter_mm: 7.94004  # bearing 1's rolling element diameter d [mm]; a number in [0.1, 500] mm (read-only)
    bearing1_pitch_diameter_mm: 39.0398  # bearing 1's pitch diameter D (more than d) [mm]; a number in [1, 5000] mm (read-only)
    bearing1_contact_angle_deg: 0.0  # bearing 1's contact angle alpha [deg]; a number in [0, 89] deg (read-only)
    bearing1b_fault: none  # localized fault of shaft 1's second bearing (its other support): none, outer (race), inner (race), ball (a rolling element) or cage; one of 'none', 'outer', 'inner', 'ball', 'cage'
    bearing1b_impulse_ns: 0.0  # impulse of each impact of bearing 1b's fault (at the centre of the load zone); 0: healthy [N s]; a number in [0, 100] N s
    bearing1b_defect_mm: 0.0  # width of bearing 1b's localized defect along the rolling direction; each impact then follows from it, the load and the speed (model/bearings.py defect_impulse) instead of impulse_ns; 0: impulse_ns sizes it [mm]; a number in [0, 20] mm
    bearing1b_defect_angle_deg: 0.0  # where bearing 1b's defect sits from the centre of the load zone: an outer-race defect stays there (0 as CWRU's @6, 90 as @3, 180 as @12), an inner race's or a ball's starts there [deg]; a number in [0, 360] deg
    bearing1b_wear_n: 0.0  # distributed wear of shaft 1's second bearing (its other support): RMS of the broadband force it adds, at 1000 rpm of its shaft (in proportion to the speed); 0: unworn [N]; a number in [0, 100000] N
    bearing1b_elements: 9  # rolling elements of shaft 1's second bearing (its other support); an integer in [3, 100] (read-only)
    bearing1b_element_diameter_mm: 7.94004  # bearing 1b's rolling element diameter d [mm]; a number in [0.1, 500] mm (read-only)
    bearing1b_pitch_diameter_mm: 39.0398  # bearing 1b's pitch diameter D (more than d) [mm]; a number in [1, 5000] mm (read-only)
    bearing1b_contact_angle_deg: 0.0  # bearing 1b's contact angle alpha [deg]; a number in [0, 89] deg (read-only)
    bearing2_fault: none  # localized fault of shaft 2's bearing (its input-side support): none, outer (race), inner (race), ball (a rolling element) or cage; one of 'none', 'outer', 'inner', 'ball', 'cage'
    bearing2_impulse_ns: 0.0  # impulse of each impact of bearing 2's fault (at the centre of the load zone); 0: healthy [N s]; a number in [0, 100] N s
    bearing2_defect_mm: 0.0  # width of bearing 2's localized defect along the rolling direction; each impact then follows from it, the load and the speed (model/bearings.py defect_impulse) instead of impulse_ns; 0: impulse_ns sizes it [mm]; a number in [0, 20] mm
    bearing2_defect_angle_deg: 0.0  # where bearing 2's defect sits from the centre of the load zone: an outer-race defect stays there (0 as CWRU's @6, 90 as @3, 180 as @12), an inner race's or a ball's starts there [deg]; a number in [0, 360] deg
    bearing2_wear_n: 0.0  # distributed wear of shaft 2's bearing (its input-side support): RMS of the broadband force it adds, at 1000 rpm of its shaft (in proportion to the speed); 0: unworn [N]; a number in [0, 100000] N
    bearing2_elements: 9  # rolling elements of shaft 2's bearing (its input-side support); an integer in [3, 100] (read-only)
    bearing2_element_diameter_mm: 7.94004  # bearing 2's rolling element diameter d [mm]; a number in [0.1, 500] mm (read-only)
    bearing2_pitch_diameter_mm: 39.0398  # bearing 2's pitch diameter D (more than d) [mm]; a number in [1, 5000] mm (read-only)
    bearing2_contact_angle_deg: 0.0  # bearing 2's contact angle alpha [deg]; a number in [0, 89] deg (read-only)
    bearing2b_fault: none  # localized fault of shaft 2's second bearing (its other support): none, outer (race), inner (race), ball (a rolling element) or cage; one of 'none', 'outer', 'inner', 'ball', 'cage'
    bearing2b_impulse_ns: 0.0  # impulse of each impact of bearing 2b's fault (at the centre of the load zone); 0: healthy [N s]; a number in [0, 100] N s
    bearing2b_defect_mm: 0.0  # width of bearing 2b's localized defect along the rolling direction; each impact then follows from it, the load and the speed (model/bearings.py defect_impulse) instead of impulse_ns; 0: impulse_ns sizes it [mm]; a number in [0, 20] mm
    bearing2b_defect_angle_deg: 0.0  # where bearing 2b's defect sits from the centre of the load zone: an outer-race defect stays there (0 as CWRU's @6, 90 as @3, 180 as @12), an inner race's or a ball's starts there [deg]; a number in [0, 360] deg
    bearing2b_wear_n: 0.0  # distributed wear of shaft 2's second bearing (its other support): RMS of the broadband force it adds, at 1000 rpm of its shaft (in proportion to the speed); 0: unworn [N]; a number in [0, 100000] N
    bearing2b_elements: 9  # rolling elements of shaft 2's second bearing (its other support); an integer in [3, 100] (read-only)
    bearing2b_element_diameter_mm: 7.94004  # bearing 2b's rolling element diameter d [mm]; a number in [0.1, 500] mm (read-only)
    bearing2b_pitch_diameter_mm: 39.0398  # bearing 2b's pitch diameter D (more than d) [mm]; a number in [1, 5000] mm (read-only)
    bearing2b_contact_angle_deg: 0.0  # bearing 2b's contact angle alpha [deg]; a number in [0, 89] deg (read-only)
    bearing3_fault: none  # localized fault of shaft 3's bearing (its input-side support): none, outer (race), inner (race), ball (a rolling element) or cage; one of 'none', 'outer', 'inner', 'ball', 'cage'
    bearing3_impulse_ns: 0.0  # impulse of each impact of bearing 3's fault (at the centre of the load zone); 0: healthy [N s]; a number in [0, 100] N s
    bearing3_defect_mm: 0.0  # width of bearing 3's localized defect along the rolling direction; each impact then follows from it, the load and the speed (model/bearings.py defect_impulse) instead of impulse_ns; 0: impulse_ns sizes it [mm]; a number in [0, 20] mm
    bearing3_defect_angle_deg: 0.0  # where bearing 3's defect sits from the centre of the load zone: an outer-race defect stays there (0 as CWRU's @6, 90 as @3, 180 as @12), an inner race's or a ball's starts there [deg]; a number in [0, 360] deg
    bearing3_wear_n: 0.0  # distributed wear of shaft 3's bearing (its input-side support): RMS of the broadband force it adds, at 1000 rpm of its shaft (in proportion to the speed); 0: unworn [N]; a number in [0, 100000] N
    bearing3_elements: 9  # rolling elements of shaft 3's bearing (its input-side support); an integer in [3, 100] (read-only)
    bearing3_element_diameter_mm: 7.94004  # bearing 3's rolling element diameter d [mm]; a number in [0.1, 500] mm (read-only)
    bearing3_pitch_diameter_mm: 39.0398  # bearing 3's pitch diameter D (more than d) [mm]; a number in [1, 5000] mm (read-only)
    bearing3_contact_angle_deg: 0.0  # bearing 3's contact angle alpha [deg]; a number in [0, 89] deg (read-only)
    bearing3b_fault: none  # localized fault of shaft 3's second bearing (its other support): none, outer (race), inner (race), ball (a rolling element) or cage; one of 'none', 'outer', 'inner', 'ball', 'cage'
    bearing3b_impulse_ns: 0.0  # impulse of each impact of bearing 3b's fault (at the centre of the load zone); 0: healthy [N s]; a number in [0, 100] N s
    bearing3b_defect_mm: 0.0  # width of bearing 3b's localized defect along the rolling direction; each impact then follows from it, the load and the speed (model/bearings.py defect_impulse) instead of impulse_ns; 0: impulse_ns sizes it [mm]; a number in [0, 20] mm
    bearing3b_defect_angle_deg: 0.0  # where bearing 3b's defect sits from the centre of the load zone: an outer-race defect stays there (0 as CWRU's @6, 90 as @3, 180 as @12), an inner race's or a ball's starts there [deg]; a number in [0, 360] deg
    bearing3b_wear_n: 0.0  # distributed wear of shaft 3's second bearing (its other support): RMS of the broadband force it adds, at 1000 rpm of its shaft (in proportion to the speed); 0: unworn [N]; a number in [0, 100000] N
    bearing3b_elements: 9  # rolling elements of shaft 3's second bearing (its other support); an integer in [3, 100] (read-only)
    bearing3b_element_diameter_mm: 7.94004  # bearing 3b's rolling element diameter d [mm]; a number in [0.1, 500] mm (read-only)
    bearing3b_pitch_diameter_mm: 39.0398  # bearing 3b's pitch diameter D (more than d) [mm]; a number in [1, 5000] mm (read-only)
    bearing3b_contact_angle_deg: 0.0  # bearing 3b's contact angle alpha [deg]; a number in [0, 89] deg (read-only)
    bearing4_fault: none  # localized fault of shaft 4's bearing (its input-side support): none, outer (race), inner (race), ball (a rolling element) or cage; one of 'none', 'outer', 'inner', 'ball', 'cage'
    bearing4_impulse_ns: 0.0  # impulse of each impact of bearing 4's fault (at the centre of the load zone); 0: healthy [N s]; a number in [0, 100] N s
    bearing4_defect_mm: 0.0  # width of bearing 4's localized defect along the rolling direction; each impact then follows from it, the load and the speed (model/bearings.py defect_impulse) instead of impulse_ns; 0: impulse_ns sizes it [mm]; a number in [0, 20] mm
    bearing4_defect_angle_deg: 0.0  # where bearing 4's defect sits from the centre of the load zone: an outer-race defect stays there (0 as CWRU's @6, 90 as @3, 180 as @12), an inner race's or a ball's starts there [deg]; a number in [0, 360] deg
    bearing4_wear_n: 0.0  # distributed wear of shaft 4's bearing (its input-side support): RMS of the broadband force it adds, at 1000 rpm of its shaft (in proportion to the speed); 0: unworn [N]; a number in [0, 100000] N
    bearing4_elements: 9  # rolling elements of shaft 4's bearing (its input-side support); an integer in [3, 100] (read-only)
    bearing4_element_diameter_mm: 7.94004  # bearing 4's rolling element diameter d [mm]; a number in [0.1, 500] mm (read-only)
    bearing4_pitch_diameter_mm: 39.0398  # bearing 4's pitch diameter D (more than d) [mm]; a number in [1, 5000] mm (read-only)
    bearing4_contact_angle_deg: 0.0  # bearing 4's contact angle alpha [deg]; a number in [0, 89] deg (read-only)
    bearing4b_fault: none  # localized fault of shaft 4's second bearing (its other support): none, outer (race), inner (race), ball (a rolling element) or cage; one of 'none', 'outer', 'inner', 'ball', 'cage'
    bearing4b_impulse_ns: 0.0  # impulse of each impact of bearing 4b's fault (at the centre of the load zone); 0: healthy [N s]; a number in [0, 100] N s
    bearing4b_defect_mm: 0.0  # width of bearing 4b's localized defect along the rolling direction; each impact then follows from it, the load and the speed (model/bearings.py defect_impulse) instead of impulse_ns; 0: impulse_ns sizes it [mm]; a number in [0, 20] mm
    bearing4b_defect_angle_deg: 0.0  # where bearing 4b's defect sits from the centre of the load zone: an outer-race defect stays there (0 as CWRU's @6, 90 as @3, 180 as @12), an inner race's or a ball's starts there [deg]; a number in [0, 360] deg
    bearing4b_wear_n: 0.0  # distributed wear of shaft 4's second bearing (its other support): RMS of the broadband force it adds, at 1000 rpm of its shaft (in proportion to the speed); 0: unworn [N]; a number in [0, 100000] N
    bearing4b_elements: 9  # rolling elements of shaft 4's second bearing (its other support); an integer in [3, 100] (read-only)
    bearing4b_element_diameter_mm: 7.94004  # bearing 4b's rolling element diameter d [mm]; a number in [0.1, 500] mm (read-only)
    bearing4b_pitch_diameter_mm: 39.0398  # bearing 4b's pitch diameter D (more than d) [mm]; a number in [1, 5000] mm (read-only)
    bearing4b_contact_angle_deg: 0.0  # bearing 4b's contact angle alpha [deg]; a number in [0, 89] deg (read-only)
    bearing_slip: 0.015  # random slip: standard deviation of each impact's interval, as a fraction of its period (1-2 % in real bearings); a number in [0, 0.1] (read-only)
    bearing_impact_scatter: 0.0  # pass-to-pass spread of each impact's strength: the standard deviation of its logarithm (log-normal, mean kept), as the element's load, speed and entry into the defect vary from pass to pass; 0: every impact alike; a number in [0, 1.5] (read-only)
    bearing_cage_modulation: 0.0  # depth of the modulation at each bearing's cage rate (FTF) of its rolling noise and of its outer-race impacts: unequal rolling elements, the larger carrying more of the load each time the cage brings it round; the rolling noise keeps its RMS; 0: equal elements; a number in [0, 1] (read-only)
    bearing_housing_frequency_hz: 4000.0  # resonance of the bearing housing that the impacts ring, before the casing path [Hz]; a number in [100, 100000] Hz (read-only)
    bearing_housing_damping: 0.03  # damping ratio of that resonance; a number in [0.001, 1] (read-only)
    bearing_housing_horizontal_gain: 0.0  # the housing's horizontal mode as the first sensor sees it, per newton of horizontal impact, relative to the vertical mode's: an impact's force splits along its direction (the defect's angle from the load zone's centre), the vertical part ringing bearing_housing_frequency_hz, the horizontal part this mode; 0: every impact rings the one vertical mode whatever its direction; a number in [0, 20] (read-only)
    bearing_housing_horizontal_frequency_hz: 4000.0  # resonance of the housing's horizontal mode [Hz]; a number in [100, 100000] Hz (read-only)
    bearing_housing_horizontal_damping: 0.03  # damping ratio of that resonance; a number in [0.001, 1] (read-only)
    bearing_ball_track_mm: 0.0  # width of the band of a ball's surface that rolls on the races: a ball defect strikes on a share (w + band) / (pi d) of its passes, its spin axis wandering; 0: on every pass [mm]; a number in [0, 50] mm (read-only)
    bearing_load_zone_factor: 0.5  # load distribution factor epsilon (Harris): 0.5 half of each bearing loaded (zero clearance), more with a preload; a number in [0.5, 10] (read-only)
    shaft1_balance_grade: 0.0  # ISO 21940-11 balance quality grade G of shaft 1's rotor (e omega at the speed it was balanced at: the start's); 0: perfectly balanced [mm/s]; a number in [0, 4000] mm/s
    shaft1_rotor_mass_kg: 10.0  # mass of shaft 1 with what it carries (the grade's unbalance and the bearings' load) [kg]; a number in [0.01, 100000] kg
    shaft1_unbalance_gmm: 0.0  # an added unbalance on shaft 1 (mass times radius); 0: none [g mm]; a number in [0, 1e+08] g mm
    shaft1_unbalance_angle_deg: 0.0  # its angle on the shaft [deg]; a number in [0, 360] deg
    shaft1_bow_um: 0.0  # bow of shaft 1 (a bent shaft: 1x with 2x); 0: straight [um]; a number in [0, 10000] um
    coupling1_offset_mm: 0.0  # parallel misalignment of coupling 1 (at shaft 1's outer end; only shaft 1's and the output shaft's have one) [mm]; a number in [0, 10] mm
    coupling1_angle_deg: 0.0  # angular misalignment of coupling 1 [deg]; a number in [0, 10] deg
    shaft2_balance_grade: 0.0  # ISO 21940-11 balance quality grade G of shaft 2's rotor (e omega at the speed it was balanced at: the start's); 0: perfectly balanced [mm/s]; a number in [0, 4000] mm/s
    shaft2_rotor_mass_kg: 10.0  # mass of shaft 2 with what it carries (the grade's unbalance and the bearings' load) [kg]; a number in [0.01, 100000] kg
    shaft2_unbalance_gmm: 0.0  # an added unbalance on shaft 2 (mass times radius); 0: none [g mm]; a number in [0, 1e+08] g mm
    shaft2_unbalance_angle_deg: 0.0  # its angle on the shaft [deg]; a number in [0, 360] deg
    shaft2_bow_um: 0.0  # bow of shaft 2 (a bent shaft: 1x with 2x); 0: straight [um]; a number in [0, 10000] um
    coupling2_offset_mm: 0.0  # parallel misalignment of coupling 2 (at shaft 2's outer end; only shaft 1's and the output shaft's have one) [mm]; a number in [0, 10] mm
    coupling2_angle_deg: 0.0  # angular misalignment of coupling 2 [deg]; a number in [0, 10] deg
    shaft3_balance_grade: 0.0  # ISO 21940-11 balance quality grade G of shaft 3's rotor (e omega at the speed it was balanced at: the start's); 0: perfectly balanced [mm/s]; a number in [0, 4000] mm/s
    shaft3_rotor_mass_kg: 10.0  # mass of shaft 3 with what it carries (the grade's unbalance and the bearings' load) [kg]; a number in [0.01, 100000] kg
    shaft3_unbalance_gmm: 0.0  # an added unbalance on shaft 3 (mass times radius); 0: none [g mm]; a number in [0, 1e+08] g mm
    shaft3_unbalance_angle_deg: 0.0  # its angle on the shaft [deg]; a number in [0, 360] deg
    shaft3_bow_um: 0.0  # bow of shaft 3 (a bent shaft: 1x with 2x); 0: straight [um]; a number in [0, 10000] um
    coupling3_offset_mm: 0.0  # parallel misalignment of coupling 3 (at shaft 3's outer end; only shaft 1's and the output shaft's have one) [mm]; a number in [0, 10] mm
    coupling3_angle_deg: 0.0  # angular misalignment of coupling 3 [deg]; a number in [0, 10] deg
    shaft4_balance_grade: 0.0  # ISO 21940-11 balance quality grade G of shaft 4's rotor (e omega at the speed it was balanced at: the start's); 0: perfectly balanced [mm/s]; a number in [0, 4000] mm/s
    shaft4_rotor_mass_kg: 10.0  # mass of shaft 4 with what it carries (the grade's unbalance and the bearings' load) [kg]; a number in [0.01, 100000] kg
    shaft4_unbalance_gmm: 0.0  # an added unbalance on shaft 4 (mass times radius); 0: none [g mm]; a number in [0, 1e+08] g mm
    shaft4_unbalance_angle_deg: 0.0  # its angle on the shaft [deg]; a number in [0, 360] deg
    shaft4_bow_um: 0.0  # bow of shaft 4 (a bent shaft: 1x with 2x); 0: straight [um]; a number in [0, 10000] um
    coupling4_offset_mm: 0.0  # parallel misalignment of coupling 4 (at shaft 4's outer end; only shaft 1's and the output shaft's have one) [mm]; a number in [0, 10] mm
    coupling4_angle_deg: 0.0  # angular misalignment of coupling 4 [deg]; a number in [0, 10] deg
    bearing1_looseness: 0.0  # mechanical looseness of bearing 1's housing or foot: 0 none .. 1 severe (a clipped, rattling load: harmonics to 10x and half orders); a number in [0, 1]
    bearing1b_looseness: 0.0  # mechanical looseness of bearing 1b's housing or foot: 0 none .. 1 severe (a clipped, rattling load: harmonics to 10x and half orders); a number in [0, 1]
    bearing2_looseness: 0.0  # mechanical looseness of bearing 2's housing or foot: 0 none .. 1 severe (a clipped, rattling load: harmonics to 10x and half orders); a number in [0, 1]
    bearing2b_looseness: 0.0  # mechanical looseness of bearing 2b's housing or foot: 0 none .. 1 severe (a clipped, rattling load: harmonics to 10x and half orders); a number in [0, 1]
    bearing3_looseness: 0.0  # mechanical looseness of bearing 3's housing or foot: 0 none .. 1 severe (a clipped, rattling load: harmonics to 10x and half orders); a number in [0, 1]
    bearing3b_looseness: 0.0  # mechanical looseness of bearing 3b's housing or foot: 0 none .. 1 severe (a clipped, rattling load: harmonics to 10x and half orders); a number in [0, 1]
    bearing4_looseness: 0.0  # mechanical looseness of bearing 4's housing or foot: 0 none .. 1 severe (a clipped, rattling load: harmonics to 10x and half orders); a number in [0, 1]
    bearing4b_looseness: 0.0  # mechanical looseness of bearing 4b's housing or foot: 0 none .. 1 severe (a clipped, rattling load: harmonics to 10x and half orders); a number in [0, 1]
    coupling_stiffness_n_per_mm: 1000.0  # lateral stiffness of the couplings: the force per mm of misalignment they pass to the shafts [N/mm]; a number in [1, 1e+07] N/mm
    coupling_span_mm: 100.0  # distance between a coupling's flex planes, over which an angular misalignment acts as an offset [mm]; a number in [1, 10000] mm
    motor_line_frequency_hz: 50.0  # supply frequency of the driving induction motor (50 or 60 on the mains; its poles follow from the speed) [Hz]; a number in [1, 400] Hz
    motor_magnetic_force_n: 0.0  # the motor's electromagnetic force at twice the line frequency, reaching the input shaft; 0: the motor is not modelled [N]; a number in [0, 1e+06] N
    motor_poles: 0  # poles of the induction motor (even); 0: the fewest whose synchronous speed is above the input speed; an integer in [0, 64] (read-only)
    motor_rated_slip: 0.0  # the motor's slip at its rated torque (0.02 .. 0.05 for induction motors): the input speed then falls with the load, T = T_rated s / s_rated (configure_by physical); 0: the speed as set, whatever the load; a number in [0, 0.5]
    motor_rated_torque_nm: 100.0  # the motor's rated torque, at motor_rated_slip [N m]; a number in [0.001, 1e+09] N m
    motor_broken_bars: 0  # broken rotor bars of the motor: each adds a 1x magnetic asymmetry with sidebands at the pole-pass frequency (needs motor_magnetic_force_n); 0: healthy; an integer in [0, 100]
    machine_mass_kg: 250.0  # mass of the machine on its foundation: the rigid-body mode's mass, 1/accelerance of the shaft forces above it [kg]; a number in [0.1, 1e+07] kg
    foundation_frequency_hz: 40.0  # the machine's rigid-body mode on its foundation in the sensor's direction (ISO 20816: rigid when 25 % above the running speed, flexible below) [Hz]; a number in [0.5, 2000] Hz (read-only)
    foundation_damping: 0.1  # damping ratio of that mode; a number in [0.001, 1] (read-only)
    accel_rate_hz: 51200.0  # sample rate of the casing accelerometer (gear/acceleration) [Hz]; a number in [1000, 1e+06] Hz (read-only)
    casing_frequency_hz: 2500.0  # natural frequency of the casing mode between the mesh and the accelerometer [Hz]; a number in [10, 100000] Hz (read-only)
    casing_damping: 0.05  # damping ratio of the casing mode; a number in [0.001, 1] (read-only)
    casing_gain_m_s2_per_n: 0.05  # casing accelerance above its mode, 1/(modal mass): acceleration per newton of mesh force [m/s^2/N]; a number in [0, 1000] m/s^2/N
    accel_mount_frequency_hz: 30000.0  # mounted resonance of the accelerometer [Hz]; a number in [100, 1e+06] Hz (read-only)
    accel_mount_damping: 0.03  # damping ratio of the mounted resonance; a number in [0.001, 1] (read-only)
    accel_lowpass_hz: 20000.0  # anti-alias low-pass cut-off (4th-order Butterworth), below accel_rate_hz/2 [Hz]; a number in [10, 500000] Hz (read-only)
    accel_noise_density: 0.001  # white noise density of the sensor and its electronics (1e-3 is about 100 ug/sqrt(Hz)) [m/s^2/sqrt(Hz)]; a number in [0, 100] m/s^2/sqrt(Hz)
    accel_sensitivity_mv_per_g: 100.0  # accelerometer sensitivity (sets the ADC's view of the signal) [mV/g]; a number in [0.01, 100000] mV/g
    accel_adc_bits: 0  # ADC resolution over +-accel_adc_range_v; 0: no quantisation or clipping [bits]; an integer in [0, 32] bits
    accel_adc_range_v: 5.0  # ADC full scale, +- this many volts [V]; a number in [0.01, 100] V
    accel2_bearing: none  # the bearing whose housing carries a second accelerometer (gear/acceleration2; the first then sits on bearing 1's): its impacts reach it whole, the other bearings' by accel_cross_gain; none: one sensor; one of 'none', '1', '1b', '2', '2b', '3', '3b', '4', '4b' (read-only)
    accel_cross_gain: 0.3  # share of a bearing's force that reaches a sensor on another bearing's housing (with two sensors); a number in [0, 1] (read-only)
    accel_cross_delay_ms: 0.2  # how much later it arrives there (the path through the casing) [ms]; a number in [0, 50] ms (read-only)
    accel2_housing_frequency_hz: 4000.0  # resonance of the housing the second sensor sits on, that the impacts ring on their way to it [Hz]; a number in [100, 100000] Hz (read-only)
    accel2_housing_damping: 0.03  # damping ratio of that resonance; a number in [0.001, 1] (read-only)
    noise_seed: 1  # seed of the sensor noise (the same seed gives the same noise, live and offline, however the run is cut into blocks); an integer in [0, 2147483647] (read-only)
    tacho_ppr: 1  # tachometer pulses per revolution [pulses/rev]; an integer in [1, 10000] pulses/rev (read-only)
    tacho_shaft: 1  # shaft the tachometer reads: 1 (input), 2 (stage 1's output) .. stages + 1 (the train's output); an integer in [1, 4] (read-only)
    natural_frequency_hz: 1000.0  # natural frequency f_n = w_n/(2 pi); tau = 2 pi f_n t [Hz]; a number in [1, 100000] Hz (read-only)
    sample_rate_hz: 20000.0  # output sample rate [Hz]; a number in [10, 1e+06] Hz (read-only)
    publish_rate_hz: 50.0  # blocks published per second [Hz]; a number in [1, 1000] Hz (read-only)
    plot_rate_hz: 1000.0  # rate of the stamped, anti-aliased streams gear/plot/signals and gear/plot/acceleration (one message per sample, for plotting tools); at most half sample_rate_hz and accel_rate_hz; 0: off [Hz]; a number in [0, 100000] Hz (read-only)
    live_view_rate_hz: 10.0  # messages per wall-clock second of the live view's streams: scope views of the last input-shaft revolution (gear/scope/acceleration, gear/scope/dte, gear/scope/mesh_force) and the slow quantities (gear/plot/summary); 0: off [Hz]; a number in [0, 30] Hz (read-only)
    real_time_factor: 1.0  # simulated seconds per wall-clock second; 0 runs as fast as possible; a number in [0, 1000]
    scenario_file: ''  # a scenario (YAML timeline of steps and ramps, gear_sim_ros/model/scenario.py) that gear_node runs from its start; a file path ('' for none) (read-only)
    scenario_running: true  # false pauses the scenario's clock (the gearbox runs on at the values in force); true resumes it; true or false
    publish_clock: true  # publish the simulation time on /clock once per block; true or false (read-only)
    stage2_teeth1: 16  # stage 2: tooth count z1 of gear 1 (input, driving); an integer in [6, 1000] (read-only)
    stage2_teeth2: 16  # stage 2: tooth count z2 of gear 2 (output); an integer in [6, 1000] (read-only)
    stage2_ra1: 0.8  # stage 2: arithmetic mean roughness Ra of gear 1's tooth surface [um]; a number in [0, 50] um
    stage2_ra2: 0.8  # stage 2: arithmetic mean roughness Ra of gear 2's tooth surface [um]; a number in [0, 50] um
    stage2_d1: 1.1  # stage 2: fractal dimension D of gear 1's tooth surface (1 < D < 2); a number in [1.01, 1.99]
    stage2_d2: 1.1  # stage 2: fractal dimension D of gear 2's tooth surface (1 < D < 2); a number in [1.01, 1.99]
    stage2_b0: 0.0  # stage 2: initial half-backlash b0, in units of the characteristic length b_c [b_c]; a number in [0, 5] b_c
    stage2_epsilon: 0.1  # stage 2: mesh stiffness variation k_har/k_hm; a number in [0, 0.9]
    stage2_zeta: 0.1  # stage 2: damping ratio c_h/(2 m_e w_n); a number in [0, 2]
    stage2_base_radius1_m: 0.05  # stage 2: base circle radius r_b1 of gear 1 [m]; a number in [0.001, 2] m (read-only)
    stage2_base_radius2_m: 0.05  # stage 2: base circle radius r_b2 of gear 2 (r_b1/r_b2 = z1/z2) [m]; a number in [0.001, 2] m (read-only)
    stage2_inertia1_kgm2: 0.00115  # stage 2: polar moment of inertia I1 of gear 1 (configure_by physical) [kg m^2]; a number in [1e-08, 10000] kg m^2 (read-only)
    stage2_inertia2_kgm2: 0.00115  # stage 2: polar moment of inertia I2 of gear 2 (configure_by physical) [kg m^2]; a number in [1e-08, 10000] kg m^2 (read-only)
    stage2_mesh_stiffness_n_per_m: 380000000.0  # stage 2: mean mesh stiffness k_hm (its variation is epsilon) [N/m]; a number in [100000, 1e+11] N/m (read-only)
    stage2_ste_amplitude_um: 50.0  # stage 2: static transmission error amplitude e_r; sets fah = e_r/b_c [um]; a number in [0, 1e+07] um
    stage2_bc_um: 1000.0  # stage 2: characteristic length b_c in micrometres: Ra enters Eq. 9 as Ra/bc_um [um]; a number in [0.1, 1e+06] um
    stage2_natural_frequency_hz: 1000.0  # stage 2: natural frequency f_n = w_n/(2 pi); tau = 2 pi f_n t [Hz]; a number in [1, 100000] Hz (read-only)
    stage2_crack1_tooth: 0  # stage 2: tooth of gear 1 with a root crack (0 .. teeth1-1; tooth 0 meshes in the first cycle); an integer in [0, 999]
    stage2_crack1_severity: 0.0  # stage 2: fraction of that tooth's mesh stiffness lost at mid-cycle by the crack; 0: healthy; a number in [0, 1]
    stage2_chip1_tooth: 0  # stage 2: tooth of gear 1 that is chipped or missing; an integer in [0, 999]
    stage2_chip1_fraction: 0.0  # stage 2: fraction of that tooth's mesh cycle over which it carries no load (1: a missing tooth); 0: healthy; a number in [0, 1]
    stage2_spall1_tooth: 0  # stage 2: tooth of gear 1 with a spall (pitting); an integer in [0, 999]
    stage2_spall1_depth_um: 0.0  # stage 2: depth of the spall: a profile deviation on that tooth's flank; 0: healthy [um]; a number in [0, 1000] um
    stage2_spall1_width: 0.3  # stage 2: fraction of the tooth's mesh cycle the spall spans; a number in [0.05, 1]
    stage2_crack2_tooth: 0  # stage 2: tooth of gear 2 with a root crack (0 .. teeth2-1; tooth 0 meshes in the first cycle); an integer in [0, 999]
    stage2_crack2_severity: 0.0  # stage 2: fraction of that tooth's mesh stiffness lost at mid-cycle by the crack; 0: healthy; a number in [0, 1]
    stage2_chip2_tooth: 0  # stage 2: tooth of gear 2 that is chipped or missing; an integer in [0, 999]
    stage2_chip2_fraction: 0.0  # stage 2: fraction of that tooth's mesh cycle over which it carries no load (1: a missing tooth); 0: healthy; a number in [0, 1]
    stage2_spall2_tooth: 0  # stage 2: tooth of gear 2 with a spall (pitting); an integer in [0, 999]
    stage2_spall2_depth_um: 0.0  # stage 2: depth of the spall: a profile deviation on that tooth's flank; 0: healthy [um]; a number in [0, 1000] um
    stage2_spall2_width: 0.3  # stage 2: fraction of the tooth's mesh cycle the spall spans; a number in [0.05, 1]
    stage2_casing_frequency_hz: 2500.0  # stage 2: natural frequency of the casing mode between the mesh and the accelerometer [Hz]; a number in [10, 100000] Hz (read-only)
    stage2_casing_damping: 0.05  # stage 2: damping ratio of the casing mode; a number in [0.001, 1] (read-only)
    stage2_casing_gain_m_s2_per_n: 0.05  # stage 2: casing accelerance above its mode, 1/(modal mass): acceleration per newton of mesh force [m/s^2/N]; a number in [0, 1000] m/s^2/N
    stage3_teeth1: 16  # stage 3: tooth count z1 of gear 1 (input, driving); an integer in [6, 1000] (read-only)
    stage3_teeth2: 16  # stage 3: tooth count z2 of gear 2 (output); an integer in [6, 1000] (read-only)
    stage3_ra1: 0.8  # stage 3: arithmetic mean roughness Ra of gear 1's tooth surface [um]; a number in [0, 50] um
    stage3_ra2: 0.8  # stage 3: arithmetic mean roughness Ra of gear 2's tooth surface [um]; a number in [0, 50] um
    stage3_d1: 1.1  # stage 3: fractal dimension D of gear 1's tooth surface (1 < D < 2); a number in [1.01, 1.99]
    stage3_d2: 1.1  # stage 3: fractal dimension D of gear 2's tooth surface (1 < D < 2); a number in [1.01, 1.99]
    stage3_b0: 0.0  # stage 3: initial half-backlash b0, in units of the characteristic length b_c [b_c]; a number in [0, 5] b_c
    stage3_epsilon: 0.1  # stage 3: mesh stiffness variation k_har/k_hm; a number in [0, 0.9]
    stage3_zeta: 0.1  # stage 3: damping ratio c_h/(2 m_e w_n); a number in [0, 2]
    stage3_base_radius1_m: 0.05  # stage 3: base circle radius r_b1 of gear 1 [m]; a number in [0.001, 2] m (read-only)
    stage3_base_radius2_m: 0.05  # stage 3: base circle radius r_b2 of gear 2 (r_b1/r_b2 = z1/z2) [m]; a number in [0.001, 2] m (read-only)
    stage3_inertia1_kgm2: 0.00115  # stage 3: polar moment of inertia I1 of gear 1 (configure_by physical) [kg m^2]; a number in [1e-08, 10000] kg m^2 (read-only)
    stage3_inertia2_kgm2: 0.00115  # stage 3: polar moment of inertia I2 of gear 2 (configure_by physical) [kg m^2]; a number in [1e-08, 10000] kg m^2 (read-only)
    stage3_mesh_stiffness_n_per_m: 380000000.0  # stage 3: mean mesh stiffness k_hm (its variation is epsilon) [N/m]; a number in [100000, 1e+11] N/m (read-only)
    stage3_ste_amplitude_um: 50.0  # stage 3: static transmission error amplitude e_r; sets fah = e_r/b_c [um]; a number in [0, 1e+07] um
    stage3_bc_um: 1000.0  # stage 3: characteristic length b_c in micrometres: Ra enters Eq. 9 as Ra/bc_um [um]; a number in [0.1, 1e+06] um
    stage3_natural_frequency_hz: 1000.0  # stage 3: natural frequency f_n = w_n/(2 pi); tau = 2 pi f_n t [Hz]; a number in [1, 100000] Hz (read-only)
    stage3_crack1_tooth: 0  # stage 3: tooth of gear 1 with a root crack (0 .. teeth1-1; tooth 0 meshes in the first cycle); an integer in [0, 999]
    stage3_crack1_severity: 0.0  # stage 3: fraction of that tooth's mesh stiffness lost at mid-cycle by the crack; 0: healthy; a number in [0, 1]
    stage3_chip1_tooth: 0  # stage 3: tooth of gear 1 that is chipped or missing; an integer in [0, 999]
    stage3_chip1_fraction: 0.0  # stage 3: fraction of that tooth's mesh cycle over which it carries no load (1: a missing tooth); 0: healthy; a number in [0, 1]
    stage3_spall1_tooth: 0  # stage 3: tooth of gear 1 with a spall (pitting); an integer in [0, 999]
    stage3_spall1_depth_um: 0.0  # stage 3: depth of the spall: a profile deviation on that tooth's flank; 0: healthy [um]; a number in [0, 1000] um
    stage3_spall1_width: 0.3  # stage 3: fraction of the tooth's mesh cycle the spall spans; a number in [0.05, 1]
    stage3_crack2_tooth: 0  # stage 3: tooth of gear 2 with a root crack (0 .. teeth2-1; tooth 0 meshes in the first cycle); an integer in [0, 999]
    stage3_crack2_severity: 0.0  # stage 3: fraction of that tooth's mesh stiffness lost at mid-cycle by the crack; 0: healthy; a number in [0, 1]
    stage3_chip2_tooth: 0  # stage 3: tooth of gear 2 that is chipped or missing; an integer in [0, 999]
    stage3_chip2_fraction: 0.0  # stage 3: fraction of that tooth's mesh cycle over which it carries no load (1: a missing tooth); 0: healthy; a number in [0, 1]
    stage3_spall2_tooth: 0  # stage 3: tooth of gear 2 with a spall (pitting); an integer in [0, 999]
    stage3_spall2_depth_um: 0.0  # stage 3: depth of the spall: a profile deviation on that tooth's flank; 0: healthy [um]; a number in [0, 1000] um
    stage3_spall2_width: 0.3  # stage 3: fraction of the tooth's mesh cycle the spall spans; a number in [0.05, 1]
    stage3_casing_frequency_hz: 2500.0  # stage 3: natural frequency of the casing mode between the mesh and the accelerometer [Hz]; a number in [10, 100000] Hz (read-only)
    stage3_casing_damping: 0.05  # stage 3: damping ratio of the casing mode; a number in [0.001, 1] (read-only)
    stage3_casing_gain_m_s2_per_n: 0.05  # stage 3: casing accelerance above its mode, 1/(modal mass): acceleration per newton of mesh force [m/s^2/N]; a number in [0, 1000] m/s^2/N
/**/diagnostics_node:
  ros__parameters:
    window_samples: 16384  # samples in the rolling analysis window (FFT length) [samples]; an integer in [256, 1048576] samples
    update_rate_hz: 10.0  # spectrum, Poincare map and status updates [Hz]; a number in [0.1, 100] Hz (read-only)
    poincare_points: 256  # latest Poincare points published on gear/poincare [points]; an integer in [8, 100000] points
    mesh_phase: 0.0  # mesh phase W tau (mod 2 pi) at which the Poincare section is taken [rad]; a number in [0, 6.28319] rad
    indicator_signal: acceleration  # signal the condition indicators analyse: acceleration (gear/acceleration, the casing accelerometer) or p (gear/p, the dynamic transmission error); one of 'acceleration', 'p' (read-only)
    tsa_points: 1024  # points per revolution of each shaft's synchronous average (more than twice the gear's tooth count) [points/rev]; an integer in [64, 65536] points/rev (read-only)
    tsa_revolutions: 10  # revolutions averaged into each synchronous average: one indicator window [rev]; an integer in [1, 100000] rev (read-only)
    tsa_shaft_orders: 3  # the shaft's own orders 1..this in the regular and harmonic signals; an integer in [0, 1000] (read-only)
    tsa_sidebands: 1  # sidebands of each mesh harmonic in the regular signal (removed from the difference signal, kept in the residual); an integer in [0, 100] (read-only)
    ser_sidebands: 6  # sidebands on each side of the first mesh harmonic in SER, and the half-width (in orders) of NB4's and the envelope spectrum's band; an integer in [1, 100] (read-only)
    envelope_band_low_hz: 2000.0  # low edge of the band whose squared envelope spectrum gives the bearing indicators (bpfo, bpfi, bsf, ftf) [Hz]; a number in [0, 1e+06] Hz (read-only)
    envelope_band_high_hz: 10000.0  # high edge of that band (at most half the signal's sample rate) [Hz]; a number in [1, 1e+06] Hz (read-only)
    iso_zone_ab_mm_s: 1.4  # ISO 20816-3 boundary of zones A (newly commissioned) and B (unrestricted long-term operation) [mm/s]; a number in [0.01, 1000] mm/s
    iso_zone_bc_mm_s: 2.8  # boundary of zones B and C (restricted operation) [mm/s]; a number in [0.01, 1000] mm/s
    iso_zone_cd_mm_s: 4.5  # boundary of zones C and D (damage likely) [mm/s]; a number in [0.01, 1000] mm/s
    indicator_baseline_s: 20.0  # the first this many seconds of windows are the healthy baseline: NA4's and NB4's ensemble and the derived thresholds' statistics [s]; a number in [0, 1e+07] s (read-only)
    indicator_warn_sigma: 5.0  # derived WARN threshold of each indicator: baseline mean + this many baseline standard deviations [sd]; a number in [0.1, 1000] sd
    indicator_error_sigma: 10.0  # derived ERROR threshold: baseline mean + this many standard deviations [sd]; a number in [0.1, 1000] sd
    rms_warn: 0.0  # WARN when rms (RMS of the synchronous average) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    rms_error: 0.0  # ERROR when rms (RMS of the synchronous average) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    kurtosis_warn: 0.0  # WARN when kurtosis (kurtosis of the synchronous average) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    kurtosis_error: 0.0  # ERROR when kurtosis (kurtosis of the synchronous average) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    crest_factor_warn: 0.0  # WARN when crest_factor (peak over RMS of the synchronous average) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    crest_factor_error: 0.0  # ERROR when crest_factor (peak over RMS of the synchronous average) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    peak_to_peak_warn: 0.0  # WARN when peak_to_peak (peak to peak of the synchronous average) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    peak_to_peak_error: 0.0  # ERROR when peak_to_peak (peak to peak of the synchronous average) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    fm0_warn: 0.0  # WARN when fm0 (peak to peak of the average over the sum of its mesh harmonics' amplitudes) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    fm0_error: 0.0  # ERROR when fm0 (peak to peak of the average over the sum of its mesh harmonics' amplitudes) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    fm4_warn: 0.0  # WARN when fm4 (kurtosis of the difference signal) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    fm4_error: 0.0  # ERROR when fm4 (kurtosis of the difference signal) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    m6a_warn: 0.0  # WARN when m6a (sixth normalised moment of the difference signal) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    m6a_error: 0.0  # ERROR when m6a (sixth normalised moment of the difference signal) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    m8a_warn: 0.0  # WARN when m8a (eighth normalised moment of the difference signal) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    m8a_error: 0.0  # ERROR when m8a (eighth normalised moment of the difference signal) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    na4_warn: 0.0  # WARN when na4 (fourth moment of the residual over the baseline residual variance squared) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    na4_error: 0.0  # ERROR when na4 (fourth moment of the residual over the baseline residual variance squared) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    nb4_warn: 0.0  # WARN when nb4 (fourth moment of the mesh-band envelope over its baseline variance squared) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    nb4_error: 0.0  # ERROR when nb4 (fourth moment of the mesh-band envelope over its baseline variance squared) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    er_warn: 0.0  # WARN when er (energy ratio: RMS of the difference over RMS of the regular signal) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    er_error: 0.0  # ERROR when er (energy ratio: RMS of the difference over RMS of the regular signal) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    ser_warn: 0.0  # WARN when ser (sideband energy ratio around the first mesh harmonic) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    ser_error: 0.0  # ERROR when ser (sideband energy ratio around the first mesh harmonic) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    env_shaft1_warn: 0.0  # WARN when env_shaft1 (envelope spectrum of the mesh band at shaft 1's order) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    env_shaft1_error: 0.0  # ERROR when env_shaft1 (envelope spectrum of the mesh band at shaft 1's order) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    env_shaft2_warn: 0.0  # WARN when env_shaft2 (envelope spectrum of the mesh band at shaft 2's order) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    env_shaft2_error: 0.0  # ERROR when env_shaft2 (envelope spectrum of the mesh band at shaft 2's order) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    raw_rms_warn: 0.0  # WARN when raw_rms (RMS of the raw window) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    raw_rms_error: 0.0  # ERROR when raw_rms (RMS of the raw window) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    raw_kurtosis_warn: 0.0  # WARN when raw_kurtosis (kurtosis of the raw window) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    raw_kurtosis_error: 0.0  # ERROR when raw_kurtosis (kurtosis of the raw window) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    raw_crest_factor_warn: 0.0  # WARN when raw_crest_factor (peak over RMS of the raw window) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    raw_crest_factor_error: 0.0  # ERROR when raw_crest_factor (peak over RMS of the raw window) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    raw_peak_to_peak_warn: 0.0  # WARN when raw_peak_to_peak (peak to peak of the raw window) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    raw_peak_to_peak_error: 0.0  # ERROR when raw_peak_to_peak (peak to peak of the raw window) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    bpfo_warn: 0.0  # WARN when bpfo (squared envelope spectrum of the shaft's bearing band at BPFO, over the squared envelope's mean (degree of cyclostationarity)) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    bpfo_error: 0.0  # ERROR when bpfo (squared envelope spectrum of the shaft's bearing band at BPFO, over the squared envelope's mean (degree of cyclostationarity)) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    bpfi_warn: 0.0  # WARN when bpfi (the same at BPFI with its shaft-rate sidebands) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    bpfi_error: 0.0  # ERROR when bpfi (the same at BPFI with its shaft-rate sidebands) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    bsf_warn: 0.0  # WARN when bsf (the same at BSF or 2 BSF, the larger) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    bsf_error: 0.0  # ERROR when bsf (the same at BSF or 2 BSF, the larger) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    ftf_warn: 0.0  # WARN when ftf (the same at FTF) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    ftf_error: 0.0  # ERROR when ftf (the same at FTF) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    velocity_rms_mm_s_warn: 0.0  # WARN when velocity_rms_mm_s (RMS of the raw window's velocity over ISO 20816-3's band (10-1000 Hz; 2-1000 Hz below 600 rpm), mm/s; its zone is iso_zone) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
    velocity_rms_mm_s_error: 0.0  # ERROR when velocity_rms_mm_s (RMS of the raw window's velocity over ISO 20816-3's band (10-1000 Hz; 2-1000 Hz below 600 rpm), mm/s; its zone is iso_zone) reaches this; 0: derived from the baseline; a number in [0, 1e+300]
/**/foxglove_node:
  ros__parameters:
    address: 127.0.0.1  # address the Foxglove WebSocket server binds to: 127.0.0.1 serves this machine only; 0.0.0.0 or a LAN address lets anyone who can reach it read every forwarded topic and set gear_node's parameters (no authentication); an IP address or host name (read-only)
    port: 8765  # TCP port of the Foxglove WebSocket server; 0 picks a free port and logs it; an integer in [0, 65535] (read-only)
    topics: ''  # topics to forward besides the package's own, comma-separated (relative names resolve in the node's namespace); comma-separated topic names ('' for none) (read-only)
    topic_pattern: ''  # also forward every topic whose full name matches this regular expression (e.g. /box[0-9]+/gear/.*); a Python regular expression ('' for none) (read-only)
    parameter_node: gear_node  # the node whose parameters Foxglove's Parameters panel reads and sets, named '<node>.<parameter>' there (relative names resolve in the node's namespace); a node name (read-only)
