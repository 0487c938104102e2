description: the oval with its right semicircle replaced by two 0.35 m quarter turns joined by 0.3 m (the car steers down to 0.329 m); at full speed the front axle runs off the tape there
start: {x: -0.5, y: -0.5, heading: 0.0}   # m, m, rad
tape_width: 0.02                          # m
closed: true
segments:
  - line: 0.7
  - arc: {radius: 0.35, angle: 90.0}
  - line: 0.3
  - arc: {radius: 0.35, angle: 90.0}
  - line: 0.7
  - arc: {radius: 0.5, angle: 180.0}
gaps: []
