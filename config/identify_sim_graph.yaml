# An identification run on the simulated rig in lockstep: sim, exciter, recorder
# (scripts/identify_sim_graph.sh). No sequencer and no controller: the exciter commands pressure
# and vacuum directly (gastro_control/excitation.py documents the plan and its safety rules).
/**:
  ros__parameters:
    use_sim_time: true               # everybody follows the simulator's /clock ...
/**/sim:
  ros__parameters:
    use_sim_time: false              # ... which owns time
    mode: "lockstep"
    start_after_reference: false     # no sequencer in this graph
    max_duration_s: 173.0            # the exciter's plan: 164 s (mode all) + 8 s more rest
    min_displacement_subscribers: 2  # start once the exciter AND the recorder listen
/**/exciter:
  ros__parameters:
    mode: "all"                      # every channel at once ("each": one after the other)
    settle_s: 10.0                   # at rest first: identify measures the noise floor here
    trigger: "measurements"          # tick on each lockstep measurement set
/**/recorder:
  ros__parameters:
    storage: "mcap"
    controller: "exciter"
