# A planar incline of 35° and 100 m height with a sharp transition to the flat: no
# curvature, so N = W cos β throughout and Heim's energy line holds exactly, H/L = µ (2.9).
name: planar incline
track:
  plane: {slope_deg: 35.0, height: 100.0}
friction: {mu: 0.4}
