description: a sampled centreline (polyline of 400 points) of an ellipse, semi-axes 0.9 m and 0.6 m, from A counter-clockwise
tape_width: 0.02                          # m
closed: true                              # the last row joins the first
polyline: ellipse.csv                     # x,y [m] per row, relative to this file
gaps: []
