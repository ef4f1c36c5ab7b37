# An identification run on the real rig: sensors, actuation, exciter, recorder, wall clock
# (scripts/identify_graph.sh). The actuation node's safety rules (clamps, interlock, watchdog)
# stay in force; the exciter keeps its own margin below the interlock on top of them.
/**:
  ros__parameters:
    use_sim_time: false
/**/sensors:
  ros__parameters:
    bus: "/dev/i2c-1"
    rate_hz: 200.0
/**/actuation:
  ros__parameters:
    backend: "pca9685"
    bus: "/dev/i2c-1"
/**/exciter:
  ros__parameters:
    mode: "all"
    trigger: "timer"
    rate_hz: 200.0
    settle_s: 10.0                   # hands off the rig: identify measures the noise floor here
/**/recorder:
  ros__parameters:
    storage: "mcap"
    controller: "exciter"
