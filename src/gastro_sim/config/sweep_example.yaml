# Example sweep: PD's proportional gain, with and without 80 ml of food (the paper's Fig. 10
# question), on the nominal truth plant and on one with 30 % stiffer bellows.
#   ros2 run gastro_sim sweep src/gastro_sim/config/sweep_example.yaml --out /tmp/sweep_example
# Writes results.csv / results.json (one row per run) and mean_rmse_mm.png (the main figure
# against plot_against, one line per food volume and plant). Variables and rules:
# gastro_sim/sweep_spec.py and gastro_sim's README, "Sweeps".
name: pd_gain_food
duration_s: 40.0                 # simulated seconds per run
skip_s: 10.0                     # left out of the figures (start-up transient)
main_figure: mean_rmse_mm        # or mean_control_norm, pa_rmse_mm, ta_control_norm, ...
plot_against: gains.kp_n_per_mm

base:                            # every run starts from this (and sim.yaml for the plant)
  controller: pd
  wave: sinusoid
  preset: paper
  seed: 7
  reference.wave_established: true   # every channel plays the wave from t = 0 (as make demo);
                                     # else TA holds its offset until the wave arrives (52 s)

runs:                            # each listed run is combined with every grid point
  - {}                                     # the plant as sim.yaml has it
  - {plant.mismatch.stiffness_scale: 1.3}  # bellows 30 % stiffer than Table 3 (sim.yaml: 1.05)

grid:                            # every combination; the last key changes fastest
  gains.kp_n_per_mm: [1.0, 2.5, 5.0, 10.0]
  food_ml: [0.0, 80.0]
