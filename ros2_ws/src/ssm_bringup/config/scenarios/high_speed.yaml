# High speed (paper Fig. 4 / Fig. 9): start at 2.0 m/s from A, full duty (top 2.2 m/s), variable kinetic friction.
vehicle_sim:
  ros__parameters:
    initial:
      x: -0.5
      y: -0.5
      theta: 0.0
      speed: 2.0
    sim:
      laps: 3             # end of the run (./scripts/run --duration/--laps override)
    motor:
      drive_duty: 1.0
    friction:
      model: 'variable'
