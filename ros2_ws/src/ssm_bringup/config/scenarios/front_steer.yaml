# Front-steer SSM (issue 15, docs/PHYSICS.md 12.2): the paper's car with its front wheels steered at 2/3 x the arm angle and its rear wheels straight; about 1.0 m/s (duty 0.45).
# The arm pivots at the front axle (vehicle.l_f) and is the wheelbase long (look_ahead); in
# steady cornering on R = 0.5 m the front axle runs on the tape, the rear axle inside it on
# sqrt(R^2 - L^2) = 0.447 m. The front servo (front_steer_servo.*) is the rear one's twin.
controller:
  ros__parameters:
    front_ratio: 0.6667   # 2L / (2L + l) with arm length l = L (section 12.2)
    rear_ratio: 0.0       # rear axle not steered
vehicle_sim:
  ros__parameters:
    initial:
      x: -0.5
      y: -0.5
      theta: 0.0
      speed: 1.0
    sim:
      laps: 2             # end of the run (./scripts/run --duration/--laps override)
    motor:
      drive_duty: 0.45
    friction:
      model: 'variable'
