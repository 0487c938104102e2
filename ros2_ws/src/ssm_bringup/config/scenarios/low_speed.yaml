# Low speed (paper Fig. 8): about 1.0 m/s (duty 0.45, top 0.99 m/s), variable friction that never drifts here.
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
