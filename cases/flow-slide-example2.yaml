# The lecture's Example 2 spiral (k = 0.3, µ = 0.3) with a mass instead of a block (§7, SPEC §4):
# a slab 200 m long and 10 m thick released with its top at β = 45°, isotropic earth pressure
# K = 1, 200 elements. The front runs out far beyond the single block released at the mass's
# centre of mass; the centre of mass stops close to it.
name: Example 2 flow-slide
model: flow
track:
  spiral: {a: 200.0, k: 0.3}
release: {slope_deg: 45.0, length: 200.0, thickness: 10.0, shape: slab}
friction: {mu: 0.3}
flow: {earth_pressure: 1.0, elements: 200}
