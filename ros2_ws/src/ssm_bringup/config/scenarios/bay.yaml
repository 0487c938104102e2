# Forklift path into a bay (open course file bay) at low speed (duty 0.45, about 1.0 m/s): the car stops where the tape ends.
/**:
  ros__parameters:
    course:
      file: 'bay'
vehicle_sim:
  ros__parameters:
    initial:
      x: -0.5
      y: -0.5
      theta: 0.0
      speed: 1.0
    sim:
      duration: 6.0       # an open path has no laps: the 4.24 m path takes about 4.5 s, then it stands
    motor:
      drive_duty: 0.45
