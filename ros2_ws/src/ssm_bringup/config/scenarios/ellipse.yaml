# Ellipse from a polyline course file (ellipse: 400 sampled points, smallest radius 0.4 m) at low speed (duty 0.45), 2 laps.
/**:
  ros__parameters:
    course:
      file: 'ellipse'
vehicle_sim:
  ros__parameters:
    initial:
      x: -0.5
      y: -0.5
      theta: 0.0
      speed: 1.0
    sim:
      laps: 2
    motor:
      drive_duty: 0.45
