"""Register maps of the rig's I2C chips, named as in their datasheets (pure constants, no I/O).

The drivers (gastro_sensors, gastro_actuation) and the register-level fakes (gastro_testing)
read the same maps: they are part of the rig's hardware description, like the addresses in
``rig.yaml``.
"""
