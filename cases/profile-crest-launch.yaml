# A 25° chute ending at a convex lip above a 55° rock wall, and a gentle run-out below
# (surveyed points, read as planes between them: reading polyline, the default for a sparse
# survey). At the lip the block takes off (at a convex corner a moving block always does),
# flies over the wall, lands on the run-out just beyond the wall's foot, loses the normal
# part of its velocity there (restitution normal 0, the default) and comes to rest on the
# gentle slope. The heights are rounded to 0.1 m, so the chute's planes meet at slight
# convex corners too: each is a hop of a few centimetres. Each flight is in the result's
# `flights`. The run-out never levels off, so the foot is given: the wall's foot.
name: crest that launches the block
track:
  profile:
    points: [[0, 400.0], [20, 390.7], [40, 381.3], [60, 372.0], [80, 362.7], [100, 353.4], [120, 344.0],
             [140, 334.7], [160, 325.4], [180, 316.1], [200, 306.7], [210, 292.5], [225, 271.0], [240, 249.6],
             [255, 228.2], [270, 206.8], [285, 185.3], [300, 163.9], [315, 142.5], [330, 121.1], [345, 99.7],
             [360, 78.2], [380, 77.8], [420, 77.0], [460, 76.2], [500, 75.4], [540, 74.6], [580, 73.8],
             [620, 73.0], [660, 72.2], [700, 71.4], [740, 70.6], [780, 69.8]]
    foot_x: 360
release: {x: 0}
friction: {mu: 0.2}
