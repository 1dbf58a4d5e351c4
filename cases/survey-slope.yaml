# A slope known from two surveyed points with their measured slopes (SPEC §1.3):
# the crown at (0, 300) m dipping 45° and the toe at (600, 0) m where the ground is flat.
# The spiral is fitted through both; the block is released at the upper point.
name: surveyed slope
track:
  survey:
    p1: {x: 0.0, z: 300.0, slope_deg: 45.0}
    p2: {x: 600.0, z: 0.0, slope_deg: 0.0}
friction: {phi_deg: 14.0}
