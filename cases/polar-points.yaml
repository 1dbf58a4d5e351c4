# The lecture's two-point fit in polar form (3.6)–(3.7): P1 (R = 150 m, θ = 240°) and
# P2 (R = 420 m, θ = 290°) around the pole; released at P1, where the slope is 79.7°.
name: polar two-point fit
track:
  polar:
    p1: {R: 150.0, theta_deg: 240.0}
    p2: {R: 420.0, theta_deg: 290.0}
friction: {mu: 0.45}
