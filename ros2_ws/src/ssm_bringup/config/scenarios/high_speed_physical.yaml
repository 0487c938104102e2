# High speed with the physical tyre model (docs/PHYSICS.md section 10): the paper's car and run
# (2.0 m/s at A, full duty, 3 laps), tyre forces scaled by the normal load, friction circles,
# load transfer and tyre relaxation instead of the friction cases of Table 3.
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
    tyre:
      model: 'physical'
