# Control latency (steps of 1 ms from frame to command) x top speed, at the paper's ratio -2.
scenario: high_speed
laps: 2
seeds: [1]
grid:
  vehicle_sim.sim.control_latency_steps: [1, 8, 16, 32]
  top_speed: [2.0, 2.5, 3.0, 3.5]
stability:
  max_front_error: 0.05
  skip_laps: 1
