# The gastro rig: the one description every node loads (through the `rig_file` parameter).
#
# ROS 2 parameter-file form, so it can also be passed as `--params-file` and inspected as
# parameters. Every value is SI (m, kg, s, N, Pa, rad); names carry their unit. Hex I2C
# addresses are written as decimal integers because ROS 2 parameter files have no hex literal.
#
# Sources: the paper's Tables 1-3 (segments, channels, RiSPA constants), the SMC ITV0030/ITV0090
# and Vishay VCNL4040 / TI TCA9548A datasheets (shared/DESIGN.md sections 2 and 6).
/**:
  ros__parameters:
    rig:
      name: "gastro antrum simulator (paper Tables 1-3)"
      lumen_volume_m3: 3.355e-4          # ~335.5 ml
      rispa_spacing_m: 0.010             # adjacent RiSPAs are 10 mm apart
      course:
        min_m: 0.0                       # full vacuum
        neutral_m: 0.006                 # no pressure, no vacuum
        max_m: 0.018                     # most pressure; beyond this the bellows may rupture

      # Table 3, per RiSPA, converted to SI literally:
      #   k_t 0.65 N/mm, k_theta 0.68 N.mm/rad, c_t 1 N.s/mm, m 1 g.
      #   c_theta is printed as "1.9 N.s/rad"; a rotational damper is N.m.s/rad, and the table's
      #   rotational stiffness is in N.mm/rad, so it is read as 1.9 N.mm.s/rad = 1.9e-3 N.m.s/rad.
      rispa:
        mass_kg: 0.001
        k_t_n_per_m: 650.0
        k_theta_nm_per_rad: 6.8e-4
        c_t_ns_per_m: 1000.0
        c_theta_nms_per_rad: 1.9e-3

      # Table 1. Positions are along the central curve, measured from the PA entrance; each
      # segment's central curve is 40 mm and holds 4 RiSPAs 10 mm apart.
      # PA's 18 bellows do not divide by 4 RiSPAs: split 5,4,5,4 (alternating, so both PA channels
      # drive 9 bellows and behave alike).
      segments:
        names: ["pa", "ma", "ta"]
        pa:
          label: "proximal antrum"
          rispas: [1, 2, 3, 4]
          bellows_per_rispa: [5, 4, 5, 4]
          rispa_positions_m: [0.005, 0.015, 0.025, 0.035]
          central_curve_m: 0.040
          average_diameter_m: 0.062
        ma:
          label: "middle antrum"
          rispas: [5, 6, 7, 8]
          bellows_per_rispa: [6, 6, 6, 6]
          rispa_positions_m: [0.045, 0.055, 0.065, 0.075]
          central_curve_m: 0.040
          average_diameter_m: 0.059
        ta:
          label: "terminal antrum"
          rispas: [9, 10, 11, 12]
          bellows_per_rispa: [6, 6, 6, 6]
          rispa_positions_m: [0.085, 0.095, 0.105, 0.115]
          central_curve_m: 0.040
          average_diameter_m: 0.058

      # Table 2. Channel order is the propagation order (PA -> TA). Each channel drives the
      # listed RiSPAs with one command; only `sensed_rispa` carries the sensor.
      #   mux_port            TCA9548A channel of this channel's VCNL4040
      #   *_regulator_pin     PCA9685 output driving the regulator's 0-10 V input (via RC + op-amp)
      #   solenoid_pin        MCP23017 GPA pin into the ULN2003A
      #   effective_area_m2   bellows area turning pressure into the RiSPA's radial force
      #                       (10 mm bellows ~ 79 mm^2: 6.5 N needs ~82 kPa)
      #   calibration         counts -> displacement, see gastro_description/calibration.py
      #   force_sensor        optional: the measured contact force on an ADS1115 input (main
      #                       bus), e.g. {adc_address: 72, positive: "ain0", negative: "gnd",
      #                       full_scale_v: 4.096, rate_sps: 860, newtons_per_volt: 2.0,
      #                       zero_v: 0.5}: F = (V - zero_v) x newtons_per_volt (docs/contact.md)
      channels:
        names: ["pa1", "pa2", "ma1", "ma2", "ta1", "ta2", "ta3"]
        pa1:
          segment: "pa"
          rispas: [1, 2]
          sensed_rispa: 1
          mux_port: 0
          pressure_regulator_pin: 0
          vacuum_regulator_pin: 7
          solenoid_pin: 0
          effective_area_m2: 7.9e-5
          calibration:
            model: "inverse_sqrt"
            coefficients: [-0.005, 1.2247, 0.0]
        pa2:
          segment: "pa"
          rispas: [3, 4]
          sensed_rispa: 3
          mux_port: 1
          pressure_regulator_pin: 1
          vacuum_regulator_pin: 8
          solenoid_pin: 1
          effective_area_m2: 7.9e-5
          calibration:
            model: "inverse_sqrt"
            coefficients: [-0.005, 1.2247, 0.0]
        ma1:
          segment: "ma"
          rispas: [5, 6]
          sensed_rispa: 5
          mux_port: 2
          pressure_regulator_pin: 2
          vacuum_regulator_pin: 9
          solenoid_pin: 2
          effective_area_m2: 7.9e-5
          calibration:
            model: "inverse_sqrt"
            coefficients: [-0.005, 1.2247, 0.0]
        ma2:
          segment: "ma"
          rispas: [7, 8]
          sensed_rispa: 7
          mux_port: 3
          pressure_regulator_pin: 3
          vacuum_regulator_pin: 10
          solenoid_pin: 3
          effective_area_m2: 7.9e-5
          calibration:
            model: "inverse_sqrt"
            coefficients: [-0.005, 1.2247, 0.0]
        ta1:
          segment: "ta"
          rispas: [9, 10]
          sensed_rispa: 9
          mux_port: 4
          pressure_regulator_pin: 4
          vacuum_regulator_pin: 11
          solenoid_pin: 4
          effective_area_m2: 7.9e-5
          calibration:
            model: "inverse_sqrt"
            coefficients: [-0.005, 1.2247, 0.0]
        ta2:
          segment: "ta"
          rispas: [11]
          sensed_rispa: 11
          mux_port: 5
          pressure_regulator_pin: 5
          vacuum_regulator_pin: 12
          solenoid_pin: 5
          effective_area_m2: 7.9e-5
          calibration:
            model: "inverse_sqrt"
            coefficients: [-0.005, 1.2247, 0.0]
        ta3:
          segment: "ta"
          rispas: [12]
          sensed_rispa: 12
          mux_port: 6
          pressure_regulator_pin: 6
          vacuum_regulator_pin: 13
          solenoid_pin: 6
          effective_area_m2: 7.9e-5
          calibration:
            model: "inverse_sqrt"
            coefficients: [-0.005, 1.2247, 0.0]

      # I2C hardware (shared/DESIGN.md section 6).
      hardware:
        i2c_bus: 1                       # /dev/i2c-1
        mux_address: 112                 # 0x70 (TCA9548A, 0x70..0x77)
        sensor_address: 96               # 0x60 (VCNL4040, fixed)
        vcnl4040:
          integration_time: "1T"         # PS_IT: 1T, 1.5T, 2T, 2.5T, 3T, 3.5T, 4T, 8T
          duty: 40                       # PS_Duty: 1/40, 1/80, 1/160, 1/320
          high_resolution: true          # PS_HD: 16-bit output
          led_current_a: 0.2             # LED_I: 50, 75, 100, 120, 140, 160, 180, 200 mA
          multi_pulse: 1                 # PS_MPS: 1, 2, 4, 8 pulses
          persistence: 1                 # PS_PERS: 1..4
          # emitter half-angle about +-15 deg (Vishay application note 84307): the full cone,
          # published as sensor_msgs/Range field_of_view by the sensors node and the simulator
          field_of_view_rad: 0.5236
        pwm_address: 64                  # 0x40 (PCA9685)
        pwm_frequency_hz: 1000.0         # into the RC low-pass in front of the op-amp
        gpio_address: 32                 # 0x20 (MCP23017)
        # Which chips make the regulators' 0-10 V: "pca9685" (PWM -> RC low-pass -> op-amp, as
        # the paper did with myRIO PWM) or "mcp4728" (12-bit DACs -> op-amp). With mcp4728,
        # regulator pin n is channel n % 4 of the chip at addresses[n // 4]; 0x60 is taken by the
        # VCNL4040s (visible on the main bus when a mux port is open), so the DACs' EEPROM
        # address bits must be reprogrammed to 0x61.. before use.
        regulator_output: "pca9685"
        mcp4728:
          addresses: [97, 98, 99, 100]   # 0x61..0x64: 4 chips x 4 channels for pins 0..15
          vref: "internal"               # internal 2.048 V reference ("vdd": VDD)
          gain: 2                        # x2: 4.096 V at full code (op-amp gain 10/4.096)

      # Regulators (SMC ITV0030 pressure, ITV0090 vacuum) and solenoids (3/2-way, 24 V).
      pneumatics:
        output_full_scale_v: 10.0        # op-amp output at 100 % PWM duty
        pressure_full_scale_pa: 500000.0 # ITV0030: 0-10 V -> 0-0.5 MPa
        vacuum_full_scale_pa: -100000.0  # ITV0090: 0-10 V -> 0 to -100 kPa
        # 3/2-way valve response. The minimum dwell on a line derives from it: a line is held
        # at least 50x this (1 s: each switch costs this time without force, at most 2 % of the
        # time, rig.py MAX_SWITCHING_SHARE), by the controller's allocation (always) and by the
        # safety core's line hysteresis (the net, off unless asked for: actuation
        # line_hysteresis; docs/safety.md, "No solenoid chatter")
        solenoid_switch_time_s: 0.02
        # the regulators' lower ends: a smaller demand is not produced (the regulator vents),
        # so it switches no line (the controller's band around the reference's force, the
        # safety core's hysteresis)
        pressure_regulator_min_pa: 1000.0    # ITV0030: 0.001 MPa
        vacuum_regulator_min_pa: -1300.0     # ITV0090: about -1.3 kPa
        solenoid_energized_line: "pressure"   # de-energized = vacuum line = safe line

      # The bellows' statics beyond Table 3's linear spring (gastro_description/bellows.py):
      #   A (1 - area_slope d / D) P = k_t (d + stiffening d^3 / (3 D^2)),  d = x - neutral_m > 0,
      #   D = max_m - neutral_m. Elastomer strain stiffening near full extension; the bellows'
      #   effective area shrinks as it extends. The pressure limit below is derived from it.
      bellows:
        stiffening: 0.6                  # spring rate +60 % at max_m
        area_slope: 0.10                 # effective area -10 % at max_m

      # Safety limits every node enforces or respects.
      limits:
        # Command clamp. A stuck sensor can make a controller ask this indefinitely while the
        # interlock (reading that sensor) never fires, so the loader refuses a value that would
        # hold a bellows `stiffness_margin` softer than k_t past displacement_interlock_m at
        # equilibrium (bellows model above): here at most 99.1 kPa (17.50 mm). 95 kPa holds such a
        # bellows at 17.2 mm and a nominal one at 15.5 mm: 9.5 mm of course above neutral stays
        # reachable (the paper's waves use 4 mm).
        pressure_max_pa: 95000.0
        stiffness_margin: 0.2            # bellows may be 20 % softer (spread, softening over
                                         # cycles) or 20 % stiffer than Table 3's k_t
        # The actuation's motion check (gastro_actuation/motion_check.py, docs/safety.md): a held
        # pressure must move the bellows at least expected_fraction of what it moves the
        # stiffest plausible one, as fast as the slowest plausible one, past the sensor's noise,
        # the pneumatic delay and tolerance_m (calibration); an identical reading for
        # stuck_time_s while the commands change is a stuck sensor. Latched until released.
        # The plausible bellows, pneumatics and noise are the identified and measured ones
        # (channels.<ch>.identified); until then the envelope (DESIGN.md section 9):
        # stiffness and damping +-unidentified_spread, unidentified_delay_s of dead time, lag
        # and the sensors' filter (30 + 150 + 30 ms), health.unmeasured_noise_m. The noise
        # bounds are set for at most false_vents_per_day per channel at readings_per_s.
        motion_check:
          expected_fraction: 0.5
          tolerance_m: 0.0001
          stuck_time_s: 0.5
          false_vents_per_day: 0.01
          readings_per_s: 200.0
          unidentified_spread: 0.3
          unidentified_delay_s: 0.21
        vacuum_min_pa: -80000.0          # ITV0090 usable range ends near -80 kPa
        displacement_interlock_m: 0.0175 # pressure cut above this (rupture at 0.018)
        command_timeout_s: 0.1           # actuation watchdog
        measurement_max_age_s: 0.05      # control: older measurements make a channel stale
        # The controller refuses a displacement further than this outside the course (or the
        # Range message's own min_range..max_range): no bellows is there. 50x raw_noise_m, so
        # noise alone never gets there, and a calibration up to 1 mm off at the course ends is
        # still used; -1 m, a reading in mm (6.0 for 6 mm), a sensor that lost its target are not.
        reading_margin_m: 0.001

      # The controller's health monitor (gastro_control/health.py): what the model and the
      # sensor may explain, so a residual beyond it is a fault and not the plant's normal spread.
      health:
        # The sensor noise is measured, never assumed (docs/health.md): on line by the monitor,
        # and per channel by `identify` (channels.<ch>.identified.noise_sd_m, quantization_m).
        # Until a channel has a measured figure the checks assume at least this much (the top
        # of the envelope the checks are designed for, 0.005-0.1 mm sd): wide and safe.
        unmeasured_noise_m: 1.0e-4
        # sd of one unfiltered calibrated reading at the far end (~2800 counts: 2 counts +
        # 0.15 % of read noise at 4.1 um per count), for the sensors node's jump check
        raw_noise_m: 2.0e-5
        # bound on the relative error of the spring and damper forces the model writes (k r with
        # the bellows statics' stiffening, c r'): stiffness and damping +-30 % of Table 3 (the
        # envelope, docs/health.md), food up to 80 ml (+28 % stiffness), the viscoelastic branch.
        model_force_uncertainty: 0.6
        # bound on the relative error of the pressure force A p: the effective area (-7 % in the
        # simulated truth, -10 % toward the stop, which the statics already carry), the
        # regulators' linearity (+-1 % F.S. = 5 kPa) and hysteresis
        area_uncertainty: 0.15
        # force the model leaves out whatever the state (N per bellows): the fluctuation at rest
        # of the paper's Fig. 8 (~0.5 N sd, correlated over ~1 s: 2.4 sd), the regulators'
        # linearity bow (+-5 kPa = 0.4 N), friction (~0.06 N), the neighbours through the frame
        # and the conduit (~60 N/m x 1 mm each).
        unmodelled_force_n: 1.2
        # regulator lag + dead time + fill of a linked pair: the command reaches the bellows
        # through about this first-order lag (ITV00x0 ~50 ms, dead time ~15 ms, fill 25-50 ms).
        pressure_time_constant_s: 0.1
        # how far the real lag may be from it (the envelope: lag 0.05-0.15 s, dead time 0-30 ms)
        lag_uncertainty_s: 0.08
        window_s: 0.5                    # each check looks at the last window_s, every 0.25 s
        threshold_sigma: 5.0             # noise statistics: flag beyond this many sd
        # a channel showing less than this fraction of the commanded force is not responding
        # (a regulator or line failure); a leak that loses more looks the same at the bellows
        no_response_fraction: 0.2
        # sensors node: a healthy sensor's raw counts never repeat this many sweeps in a row
        # (2 counts of read noise: P(repeat) < 0.3 per sweep)
        stuck_sweeps: 40

      # The admittance laws (admittance_<law>, gastro_control/admittance.py, docs/contact.md):
      # how a ring yields to what it squeezes. A DESIGN CHOICE of the lab (how hard the rig may
      # press on a sample, how it gives way), not a measured constant. Per channel the reference
      # yields by e >= 0 (outward): M e'' + B (e' - r') + K e = F - F_engage, F the channel's
      # contact force (<ch>/contact_force), F_engage = engage_fraction x force_threshold_n, and
      # r' the reference's inward velocity (counted while the ring is engaged): the yield starts
      # before the force reaches the threshold, and what the reference presses further into a
      # sample is absorbed instead of becoming force. Design rules: B / sample stiffness (a
      # gelatin or a balloon, 0.5-2 N/mm) well above the ring's tracking time constant
      # (~0.2 s) so the force loop does not ring; M / B ~0.1 s smooths entry and exit; K small
      # (a force past F_engage of K x e holds a yield e).
      admittance:
        force_threshold_n: 0.5           # the contact force a ring should stay under
        engage_fraction: 0.5             # yield from 0.25 N on
        stiffness_n_per_m: 50.0          # 0.05 N per mm of yield
        damping_ns_per_m: 1000.0         # force loop ~1-2 rad/s on a 1-2 N/mm sample
        mass_kg: 100.0                   # M / B = 0.1 s
        max_yield_m: 0.004               # at most the paper's wave amplitude
