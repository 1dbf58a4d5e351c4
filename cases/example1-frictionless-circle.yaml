# The lecture's Example 1 (§4): a frictionless circular track, released from rest where
# it is vertical (β = 90°). Analytic: v_foot = √(2 g a) = 44.29 m/s (4.13), N/W = 3 cos β
# so N/(W cos β) = 3 everywhere (4.10–4.11); with µ = 0 the run-out on the flat is unbounded.
name: Example 1 — frictionless circle
track:
  circle: {radius: 100.0}
release: {slope_deg: 90.0}
friction: {mu: 0.0}
