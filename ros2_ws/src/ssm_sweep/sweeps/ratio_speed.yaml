# Steer ratio x top speed (high-speed start from A, at speed): where does the SSM stop tracking?
scenario: high_speed
laps: 2                       # the first lap is the start transient (stability.skip_laps: 1)
seeds: [1]
grid:
  controller.rear_ratio: [-0.5, -0.75, -1.0, -1.5, -2.0, -2.5, -3.0, -3.5, -4.0]
  top_speed: [1.0, 1.5, 2.0, 2.5, 3.0, 3.25, 3.5, 3.75, 4.0]   # m/s; the stock motor: 2.2
stability:
  max_front_error: 0.05       # m, largest front-axle error over lap 2
  skip_laps: 1
