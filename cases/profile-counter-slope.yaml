# A surveyed ground line (cases/profile-counter-slope.csv: x, z every 25 m, with ±0.3 m of
# survey noise): a concave rock slope 960 m high into a valley floor, and the opposite
# valley side beyond. The block released near the crest runs up the counter-slope to x = 1886 m
# (its reach), turns, and comes to rest on the far side at 1625 m, 20 m above the foot. Dense
# and noisy, the survey is read as a smoothing spline at the noise it shows (smoothing_rms in
# the result, 0.31 m).
name: surveyed slope with a counter-slope
track:
  profile:
    csv: profile-counter-slope.csv
release: {x: 50.0}
friction: {mu: 0.3}
