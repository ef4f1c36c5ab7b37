# Parameters of the actuation node on the rig (pass with --params-file). Defaults shown; the
# limits themselves (pressure_max_pa, vacuum_min_pa, displacement_interlock_m) and the watchdog
# time (limits.command_timeout_s) live in the rig description,
# gastro_description/config/rig.yaml. Every key is checked against the node's declarations.
/**/actuation:
  ros__parameters:
    backend: "pca9685"            # pca9685 | mcp4728 (must match rig hardware.regulator_output) | dry_run
    bus: ""                       # "" = the rig's hardware.i2c_bus
    rate_hz: 200.0                # safety and output tick (node clock)
    interlock_hysteresis_m: 0.0005
    displacement_timeout_s: 0.2
    require_displacement: true
