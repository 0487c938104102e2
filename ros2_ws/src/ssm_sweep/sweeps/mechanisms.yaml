# Steering mechanisms (issue 15, docs/PHYSICS.md 12) x top speed: rear-steer (paper, -2), front-steer (2/3), reverse-phase 4WS (1/2, -1/2).
scenario: high_speed
laps: 2                       # the first lap is the start transient (stability.skip_laps: 1)
seeds: [1]
together:                     # one mechanism = one (front_ratio, rear_ratio) pair
  - {controller.front_ratio: [0.0, 0.6667, 0.5], controller.rear_ratio: [-2.0, 0.0, -0.5]}
grid:
  top_speed: [1.0, 1.5, 2.0, 2.5, 3.0]   # m/s; the stock motor: 2.2
stability:
  max_front_error: 0.05       # m, largest front-axle error over lap 2
  skip_laps: 1
