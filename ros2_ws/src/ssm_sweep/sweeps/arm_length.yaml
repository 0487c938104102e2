# Arm length L (look_ahead, one fact for camera and controller) x top speed, at the paper's ratio -2.
scenario: high_speed
laps: 2
seeds: [1]
grid:
  look_ahead: [0.1, 0.15, 0.225, 0.3, 0.4, 0.5]               # arm length L [m]; wheelbase l_f + l_r = 0.225
  top_speed: [2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0]   # m/s; the stock motor: 2.2
stability:
  max_front_error: 0.05
  skip_laps: 1
