"""gastro_actuation: pressure/vacuum regulators and solenoids over I2C, with every safety rule.

Pure modules (no rclpy): ``safety`` (the safety core), ``outputs`` (scaling, pin map,
backends), ``pca9685`` / ``mcp4728`` / ``mcp23017`` (drivers; their datasheet register maps are in
``gastro_description.registers``), ``i2c`` (the bus the drivers see). The node is
``actuation_node``; the register-level fakes are gastro_testing's (``bus:=fake``).
"""
