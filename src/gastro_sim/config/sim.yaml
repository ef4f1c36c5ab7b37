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

      # Samples squeezed by the rings (gastro_sim.contact; curves, derivations and how to measure
      # your own: docs/contact.md). `sample` picks one of `names` ("none": an empty lumen; the
      # food volumes above are the `food` section). Forces in N, lengths in m, per listed RiSPA
      # (one value = the same for each). NOT measured: sized to this rig's forces (a RiSPA's
      # spring gives 2.6 N at 4 mm, its bellows 7.5 N at 95 kPa) so that a squeeze matters.
      contact:
        sample: "none"
        names: ["gelatin_regular", "gelatin_irregular", "balloon"]
        gelatin_regular:                 # a cylinder of gelatin, 56 mm across, in the MA
          kind: "solid"
          rispas: [5, 6, 7, 8]
          gap_m: [0.0015]                # MA's 29.5 mm radius less the piece's 28 mm
          force_at_1mm_n: [0.8]          # virgin curve F1 (depth / 1 mm)^n
          exponent: 1.5                  # Hertz: a curved elastic body under a flat pad
          recovery_fraction: 0.85        # 15 % of the deepest squeeze stays as a dent ...
          unloading_exponent: 2.0
          recovery_time_constant_s: 3.0  # ... and heals with this time constant
          damping_s_per_m: 50.0          # Hunt-Crossley alpha: +6.5 % at the wave's 1.3 mm/s
        gelatin_irregular:               # a broken piece across MA and TA: uneven gap and stiffness
          kind: "solid"
          rispas: [4, 5, 6, 7, 8, 9]
          gap_m: [0.0025, 0.0010, 0.0006, 0.0018, 0.0012, 0.0028]
          force_at_1mm_n: [0.6, 1.2, 1.0, 1.4, 0.7, 0.9]
          exponent: 1.6
          recovery_fraction: 0.75
          unloading_exponent: 2.5
          recovery_time_constant_s: 5.0
          damping_s_per_m: 50.0
        balloon:                         # an air-filled latex balloon, 54 mm across, in the TA
          kind: "balloon"
          rispas: [9, 10, 11, 12]
          gap_m: [0.0025, 0.0015, 0.0015, 0.0025]  # its ends curve away from the outer rings
          radius_m: 0.027
          volume_m3: 8.2e-5              # 4/3 pi r^3
          inflation_pressure_pa: 3000.0  # a toy latex balloon's over-pressure
          pad_width_m: 0.010             # a RiSPA's face: the 10 mm spacing
          damping_s_per_m: 5.0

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
