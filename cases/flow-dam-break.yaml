# The dam break on an incline of Mangeney, Heinrich & Roche (2000), SPEC §4.4: a slab 2 km long and
# 10 m thick at rest on a 30° plane, bed friction δ = 20°, K = 1, 400 elements, no curvature.
# Its closed form holds until the disturbance from the top arrives; here it runs on to rest on the flat.
name: dam break on a 30° incline
model: flow
track:
  plane: {slope_deg: 30.0, height: 1500.0}
release: {length: 2000.0, thickness: 10.0}
friction: {phi_deg: 20.0}
curvature: false
flow: {elements: 400}
