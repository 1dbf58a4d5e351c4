# A block that does not move: at β = 20°, tan β = 0.36 does not exceed µ = 0.5, so static
# friction holds it at the release. A result ("no release"), not an error.
name: held by friction
track:
  spiral: {a: 200.0, alpha_deg: 73.3}
release: {slope_deg: 20.0}
friction: {mu: 0.5}
