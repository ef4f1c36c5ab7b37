# Parameters of the actuation node on the rig (pass with --params-file). Defaults shown; the
# limits themselves (pressure_max_pa, vacuum_min_pa, displacement_interlock_m) live in the rig
# description, gastro_description/config/rig.yaml.
/**/actuation:
  ros__parameters:
    backend: "pca9685"            # pca9685 | mcp4728 (must match rig hardware.regulator_output) | dry_run
    # bus: ""                    # "" = the rig's hardware.i2c_bus (the rig file holds it)
    rate_hz: 200.0                # safety and output tick (node clock)
    # command_timeout_s: the watchdog, defaults to the rig's limits.command_timeout_s
    interlock_hysteresis_m: 0.0005
    displacement_timeout_s: 0.2
    require_displacement: true
