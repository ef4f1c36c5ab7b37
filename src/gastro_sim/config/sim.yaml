# The simulated rig's truth plant: every parameter the simulator uses that the rig description
# (gastro_description/config/rig.yaml) does not already hold. Loaded by gastro_sim.config into
# frozen dataclasses; a wrong key or value is one line naming this file and the key.
#
# ROS 2 parameter-file form (like rig.yaml). Every value is SI; names carry their unit. Why each
# value is plausible is written in src/gastro_sim/README.md ("Plant parameters").
/**:
  ros__parameters:
    sim:
      seed: 7                            # one seed -> bit-for-bit the same run (plant spread, noise)
      step_s: 0.005                      # measurement / command period (lockstep and batch)
      substeps: 1                        # integrator steps per step (Rosenbrock ROS2, L-stable;
                                         # 0.2 um from a Radau reference at 5 ms, see tests)

      # The truth differs from the controllers' model (Table 3 in rig.yaml) on purpose.
      mismatch:
        mass_scale: 1.0
        stiffness_scale: 1.05            # bellows a little stiffer than Table 3 says
        damping_scale: 0.85
        area_scale: 0.93                 # effective area smaller than the rig's nominal 79 mm^2
        spread: 0.05                     # per-RiSPA relative spread (seeded), linked pairs differ

      mechanics:
        stiffening: 0.6                  # the spring rate rises by this fraction toward max_m
        area_slope: 0.10                 # effective area falls by this fraction from neutral to max_m
        stop_stiffness_n_per_m: 2.0e+5   # hard stops at min_m (bellows collapsed) and max_m
        stop_damping_ns_per_m: 500.0
        viscoelastic_ratio: 0.25         # Maxwell (SLS / 1-term Prony) branch stiffness / k_t
        viscoelastic_time_constant_s: 5.0
        friction_force_n: 0.06           # Dahl friction: rate-independent hysteresis level
        friction_presliding_m: 2.0e-4    # displacement to reach it after a reversal
        velocity_smoothing_m_per_s: 1.0e-5
        coupling_stiffness_n_per_m: 60.0 # neighbouring RiSPAs through the shared frame
        coupling_damping_ns_per_m: 40.0
        conduit_stiffness_n_per_m: 50.0  # inner PDMS conduit at PA's radius; scales (R_pa / R)^2

      pneumatics:
        regulator_time_constant_s: 0.05  # ITV00x0 output lag with a small load
        regulator_dead_time_s: 0.015
        fill_time_constant_s: 0.025      # tube + bellows of one RiSPA; a linked pair doubles it
        pressure_regulator_min_pa: 1000.0    # ITV0030 lower end: a smaller command vents
        vacuum_regulator_min_pa: -1300.0     # ITV0090 lower end (closest to 0)
        pressure_supply_pa: 300000.0     # what the compressor line gives the ITV0030
        vacuum_supply_pa: -90000.0       # what the vacuum pump reaches
        command_resolution_pa: 122.0     # 12-bit PWM on a 500 kPa full scale
        switching_deadband_pa: 0.0       # both commands below this: the solenoid keeps its line

      # VCNL4040: the TRUE counts curve (differs a little from the rig's fitted calibration):
      #   counts = ambient_counts + (gain / (x - offset_m)) ** exponent
      sensor:
        sample_period_s: 0.00485         # 1T at duty 1/40
        offset_m: -0.00505
        gain: 1.2247
        exponent: 2.003
        ambient_counts: 60.0
        noise_counts: 2.0                # constant read noise (sd)
        noise_fraction: 0.0015           # shot-like noise, sd = fraction * counts
        counts_max: 65535                # 16-bit (PS_HD)
        filter_cutoff_hz: 10.0           # gastro_sensors' Butterworth low-pass (0 = off) ...
        filter_order: 2                  # ... run at the step rate, as the sensors node runs it

      # Food content: a balloon of honey-like fluid in the lumen (0 = empty stomach).
      food:
        volume_m3: 0.0                   # 0 .. 80 ml (4.0e-5 = 40 ml)
        stiffness_n_per_m: 180.0         # balloon + displaced fluid, at fill fraction 1
        damping_ns_per_m: 400.0          # viscous flow of the fluid, at fill fraction 1
        contact_smoothing_m: 3.0e-4

      # What a real rig has that this nominal plant lacks (gastro_sim.rig_effects): every effect
      # off here (0); config/rig_like.yaml switches them on (plant:=rig_like). Plausible ranges
      # and their sources: src/gastro_sim/README.md, "Rig-like effects".
      effects:
        itv_hysteresis_pa: 0.0           # ITV play width (datasheet 0.5 % F.S. = 2.5 kPa)
        itv_linearity_pa: 0.0            # ITV linearity bow amplitude (+-1 % F.S. = 5 kPa)
        pwm_filter_time_constant_s: 0.0  # RC after the PWM output (0 = none)
        pwm_ripple_scale: 0.0            # the RC's ripple at rig.yaml's PWM frequency (1 = the
                                         # RC formula's amplitude, 0 = none)
        orifice_conductance_m3_per_s_pa: 0.0  # ISO 6358 sonic conductance C of the line (0 = the
                                         # linear fill of pneumatics.fill_time_constant_s)
        orifice_critical_ratio: 0.3      # ISO 6358 b
        chamber_volume_m3: 5.0e-6        # bellows + tubing of one RiSPA (a pair doubles it)
        switch_transient_fraction: 0.0   # solenoid dead volume / chamber volume
        sensor_drift_m_per_s: 0.0        # displacement-equivalent drift of the readings
        mullins_softening: 0.0           # stiffness lost after much travel (fraction)
        mullins_travel_m: 0.1            # travel over which it sets in
        loop_delay_s: 0.0                # mux sweep + compute + transport, added to dead time
        closure_radius_m: 0.0            # free lumen radius where the closing walls meet
        closure_stiffness_n_per_m: 0.0   # contact stiffness past it (0 = none)
        rest_offset_sd_m: 0.0            # spread of the unpressurised rest around 6 mm (seeded)
        rest_fluctuation_force_n: 0.0    # sd of the rest fluctuation force (seeded OU, Fig. 8)
        rest_fluctuation_time_s: 0.2     # its correlation time
