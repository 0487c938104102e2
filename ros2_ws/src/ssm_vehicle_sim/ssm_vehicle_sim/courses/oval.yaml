description: the paper's oval as a file (two 0.5 m semicircles joined by 0.7 m straights); gives the built-in oval's runs bit for bit
start: {x: -0.5, y: -0.5, heading: 0.0}   # m, m, rad: A, the left end of the bottom straight
tape_width: 0.02                          # m
closed: true
segments:
  - line: 0.7                             # m
  - arc: {radius: 0.5, angle: 180.0}      # m, deg (positive: left, CCW)
  - line: 0.7
  - arc: {radius: 0.5, angle: 180.0}
gaps: []
