# High speed with static friction only (case 1 forever): what the run looks like without the drift model.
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
      model: 'static'
