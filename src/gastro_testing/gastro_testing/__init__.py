"""Test-only support for gastro's tests and benchmarks; never a runtime dependency.

``processes`` (node processes on an isolated DDS domain, waiting), ``fake_sensor_bus`` and
``fake_actuation_bus`` (register-level fakes of the rig's chips, from the datasheets),
``rig_buses`` (the ``fake:`` bus spec the sensors and actuation nodes open through their
``bus`` parameter), ``synthetic_bags`` (bags with known figures for the analysis), ``netns``
(network namespaces joined by a veth pair, always removed; dead runs' leftovers removed) and
``shm`` (Fast DDS shared-memory files no live process uses, removed before a run).
"""
