# Example sweep: PD's proportional gain against the paper's model-based laws, three seeds each.
#   ros2 run gastro_sim sweep src/gastro_sim/config/sweep_example.yaml --out /tmp/sweep_example
# Writes results.csv / results.json (one row per run) and mean_rmse_mm.png (the main figure
# against plot_against). Variables and rules: gastro_sim/sweep_spec.py; README "Sweeps".
name: pd_gain
duration_s: 40.0                 # simulated seconds per run
skip_s: 10.0                     # left out of the figures (start-up transient)
main_figure: mean_rmse_mm        # or mean_control_norm, pa_rmse_mm, ta_control_norm, ...
plot_against: gains.kp_n_per_mm

base:                            # every run starts from this (and sim.yaml for the plant)
  wave: sinusoid
  preset: paper
  food_ml: 0.0

runs:                            # each listed run is combined with every grid point
  - {controller: pd}
  - {controller: fh_sdre}

grid:                            # every combination; the last key changes fastest
  gains.kp_n_per_mm: [1.0, 2.5, 5.0, 10.0]
  seed: [1, 2, 3]
