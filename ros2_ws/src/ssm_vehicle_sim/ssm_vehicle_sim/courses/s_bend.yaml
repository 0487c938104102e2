description: a loop with a lane change (0.15 m to the left) on the bottom straight and an S-bend at the top, closed by a 0.656 m U-turn
start: {x: -0.5, y: -0.5, heading: 0.0}   # m, m, rad: A, where the default initial pose puts the car
tape_width: 0.02                          # m
closed: true
segments:
  - line: 0.2
  - arc: {radius: 0.8, angle: 25.0}       # lane change: left ...
  - arc: {radius: 0.8, angle: -25.0}      # ... and back to the first heading, 0.150 m to the left
  - line: 0.2
  - arc: {radius: 0.5, angle: 180.0}      # right U-turn
  - line: 0.1
  - arc: {radius: 0.45, angle: -35.0}     # S-bend: right ...
  - arc: {radius: 0.45, angle: 35.0}      # ... then left, 0.163 m further up
  - line: 0.45997
  - arc: {radius: 0.656335, angle: 180.0} # left U-turn back to A
gaps: []
