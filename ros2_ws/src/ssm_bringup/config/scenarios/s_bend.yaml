# S-bend and lane change (course file s_bend): the paper's car at low speed (duty 0.45, about 1.0 m/s), 2 laps.
/**:
  ros__parameters:
    course:
      file: 's_bend'      # one course for the plant and the camera (bundled course file)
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
