# The rig-like plant (plant:=rig_like): laid over config/sim.yaml key by key (gastro_sim.config
# refuses a key sim.yaml does not have). Every rig-like effect on, each at a value inside its
# plausible range (src/gastro_sim/README.md, "Rig-like effects", gives each range and source).
# Not fitted: config/rig_like_fit.yaml holds what `ros2 run gastro_sim fit_paper` fitted.
/**:
  ros__parameters:
    sim:
      effects:
        itv_hysteresis_pa: 2500.0        # SMC ITV00x0: hysteresis 0.5 % F.S. of 500 kPa
        itv_linearity_pa: 5000.0         # linearity +-1 % F.S. (seeded bow per channel)
        pwm_filter_time_constant_s: 0.01 # e.g. 10 kOhm x 1 uF after the PWM pin
        pwm_ripple_scale: 1.0            # the RC formula's ripple at rig.yaml's PWM frequency
        orifice_conductance_m3_per_s_pa: 4.0e-10   # ~0.04 dm3/(s bar): a micro 3-port valve
        orifice_critical_ratio: 0.3
        chamber_volume_m3: 5.0e-6
        switch_transient_fraction: 0.1   # valve + fitting dead volume ~10 % of the chamber
        sensor_drift_m_per_s: 5.0e-7     # ~0.03 mm per minute (IR LED warm-up)
        mullins_softening: 0.05
        mullins_travel_m: 0.1
        loop_delay_s: 0.005              # seven sensors through the mux + compute + transport
        closure_radius_m: 0.0205         # the closing walls meet the conduit: TA (29 mm) first
        closure_stiffness_n_per_m: 300.0
        rest_offset_sd_m: 5.0e-5
        rest_fluctuation_force_n: 0.5
        rest_fluctuation_time_s: 1.0
