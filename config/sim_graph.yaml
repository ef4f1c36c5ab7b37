# The simulated rig in lockstep: sequencer, controller, sim, recorder (scripts/sim_graph.sh).
# ROS 2 parameter-file form; entries apply in order, so a node's own section overrides `/**`.
# Each package's config/<node>.yaml documents every parameter; only what the graph needs is here.
/**:
  ros__parameters:
    use_sim_time: true               # everybody follows the simulator's /clock ...
/**/sim:
  ros__parameters:
    use_sim_time: false              # ... which owns time
    mode: "lockstep"                 # sim time advances when every channel's commands arrived
    max_duration_s: 60.0             # one full wave-period set, then the run ends by itself
    min_displacement_subscribers: 2  # start once the controller AND the recorder listen
/**/controller:
  ros__parameters:
    controller: "fh_sdre"
    trigger: "measurements"          # tick on each lockstep measurement set
/**/sequencer:
  ros__parameters:
    preset: "paper"                  # 0.05 Hz, 4 mm around the 6 mm neutral
    wave_established: true           # every channel runs the wave from t = 0 (a 60 s run holds
                                     # three ACWs in TA too, not only after the 52 s lag)
/**/recorder:
  ros__parameters:
    storage: "mcap"
    poll_period_s: 0.1               # wall s between takes (10000 queued per topic: ample)
