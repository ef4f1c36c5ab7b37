# gastro controller node (gastro_control/controller_node.py). Pass with --params-file. Every key
# is checked against the node's declarations (test_parameter_table.py); the table of all of
# them, with their meaning, is in src/gastro_control/README.md.
# Gains are in the controllers' unit system: mm, N, s (see gastro_control/model.py for why).
# Defaults are the paper's tuning (Q = S = 100 I, R = I, kp = 5 N/mm, kd = 1 N.s/mm).
# profile: engineered (tracking form, model feedforward) | paper (the laws as printed); see
# src/gastro_control/README.md for every difference. With u_unit kilopascal the gains that
# multiply or weigh u (kp, kd, r_weight) are per kPa instead of per N.
/**/controller:
  ros__parameters:
    controller: "fh_sdre"            # a law of gastro_control/registry.py (switchable, bumpless)
    profile: "engineered"            # engineered | paper (switchable, bumpless)
    u_unit: "newton"                 # newton (N per bellows) | kilopascal (chamber pressure)
    trigger: "timer"                 # timer (rig) | measurements (lockstep simulator)
    rate_hz: 200.0                   # control rate in timer mode
    health_reaction: "hold"          # report | hold (the channel at 0/0) | stop (every channel)
    # measurement_max_age_s: 0 = the rig's limits.measurement_max_age_s (rig.yaml holds it)
    q_weight: 100.0                  # Q = q I per bellows on [r (mm), r_dot (mm/s)]
    s_weight: 100.0                  # FH-SDRE terminal weight S = s I
    r_weight: 1.0                    # R per bellows input (u_unit^2: N^2 or kPa^2)
    kp_n_per_mm: 5.0                 # PD (u_unit per mm)
    kd_ns_per_mm: 1.0                # PD (u_unit.s per mm)
    sdre_horizon_s: 20.0             # FH-SDRE horizon (one ACW period at 0.05 Hz)
    sdre_rearm_s: 0.05               # re-arm a full horizon when the time to go falls below this
    velocity_filter_s: 1.0           # error-rate filter (s); keep control step / this <= ~0.2
    fl_input_weight: "profile"       # profile | force (R on M v) | acceleration (R on v, Eq. 10)
    switching_rule: "profile"        # profile | feedforward (the reference's force) | force
                                     # (sign of u) | measurement (Fig. 5c: vs 6 mm)
    force_deadband_n: 0.02           # force rule hysteresis (N)
    measurement_deadband_m: 0.0002   # measurement rule hysteresis (m)
    bumpless_time_constant_s: 0.5    # fade of the offset after a switch or a retune
