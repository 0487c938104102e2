# Tight curve (course file tight_curve, two 0.35 m quarter turns) at full speed (2.0 m/s): the front axle runs off the tape in the tight turns (at low speed it stays on it).
/**:
  ros__parameters:
    course:
      file: 'tight_curve'
vehicle_sim:
  ros__parameters:
    initial:
      x: -0.5
      y: -0.5
      theta: 0.0
      speed: 2.0
    sim:
      laps: 2
    motor:
      drive_duty: 1.0
