# gastro_sequencer: parameters of the `sequencer` node (ROS 2 parameter-file form).
#   ros2 run gastro_sequencer sequencer --ros-args -r __ns:=/gastro --params-file sequencer.yaml
# Every wave value set to a negative number (-1.0) takes the preset's value; any other value
# overrides it. Wave values, rate and preview can be changed at run time; a change that would
# make a bad reference (e.g. beyond the 18 mm bellows course) is refused with a reason and the
# running wave is kept. Changes and ~/stop fade over transition_s; ~/start and ~/restart set
# phase zero at once.
/**/sequencer:
  ros__parameters:
    # rig_file: ""                  # default: gastro_description's config/rig.yaml
    preset: "paper"                 # paper | normal | bradygastria | tachygastria | weak
    wave: ""                        # "" (preset's shape, or recorded if csv_file is set) |
                                    # sinusoid | sawtooth | recorded
    frequency_hz: -1.0              # paper 0.05 Hz (3 per minute)
    amplitude_m: -1.0               # paper 0.004 m
    offset_m: -1.0                  # paper 0.006 m (the bellows' neutral)
    wave_speed_m_s: -1.0            # paper 0.002 m/s: PA -> TA (120 mm) in 60 s
    # segment_lags_s: [0.0, 20.0, 40.0]   # explicit lag per segment (s, rig order pa, ma, ta)
                                    # instead of wave_speed_m_s; unset/empty: from the speed
    sawtooth_edge_s: 0.5            # the sawtooth's fall takes this long (C2 blend); 0 = jump
    csv_file: ""                    # recorded trajectory (time_s, displacement_mm | <ch>_mm ...)
    csv_end: "hold"                 # after the recording: hold (last sample) | loop
    wave_established: false         # true: the wave already travels at phase zero (no channel
                                    # holds until it arrives); sinusoid/sawtooth only
    transition_s: 2.0               # fade of ~/stop and run-time changes (s); 0 = at once
    rate_hz: 50.0                   # reference messages per second (node clock, sim time aware)
    preview_points: 21              # points per message; point 0 = now
    preview_dt_s: 0.05              # their spacing: 21 x 0.05 s = a 1 s preview
    autostart: true                 # start at the first tick (after /clock on sim time)
