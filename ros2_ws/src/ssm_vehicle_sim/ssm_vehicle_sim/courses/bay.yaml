description: an open forklift path from A along an aisle, up and back along a second aisle, ending in a bay; the car stops where the tape ends
start: {x: -0.5, y: -0.5, heading: 0.0}   # m, m, rad
tape_width: 0.02                          # m
closed: false                             # an open path: no laps, the tape ends in the bay
segments:
  - line: 1.0                             # first aisle
  - arc: {radius: 0.5, angle: 90.0}
  - line: 0.3
  - arc: {radius: 0.4, angle: 90.0}
  - line: 0.6                             # second aisle, back towards -x
  - arc: {radius: 0.4, angle: 90.0}       # turn into the bay
  - line: 0.3                             # the bay
gaps: []
