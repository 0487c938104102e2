# Critical speed with the paper tyre model (docs/PHYSICS.md section 11): top speed at the paper's ratio -2.
scenario: high_speed
laps: 2
seeds: [1]
grid:
  top_speed: [2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 6.0]
stability:
  max_front_error: 0.05
  skip_laps: 1
