# Reverse-phase four-wheel-steer SSM (issue 15, docs/PHYSICS.md 12.3): front at +1/2, rear at -1/2 x the arm angle; about 1.0 m/s (duty 0.45).
# The arm pivots at the front axle (vehicle.l_f) and is the wheelbase long (look_ahead): then
# delta = phi / 2 holds exactly at every radius, and in steady cornering both axles run on the
# tape (the turn centre is abeam the middle of the wheelbase).
controller:
  ros__parameters:
    front_ratio: 0.5
    rear_ratio: -0.5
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
