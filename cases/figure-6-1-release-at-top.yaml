# For the lecture's Figure 6-1 (run it with `runout sweep-mu`): the Example-2 spiral
# released where it is vertical. H/L ≈ µ at low friction and grows faster than µ at high
# friction (H/L − µ = 0.005 at µ = 0.05, 0.48 at µ = 1, 2.1 at µ = 5). Released at 45°
# instead, the block creeps as µ nears tan 45° and H/L falls back onto Heim's line.
# N/(W cos β) is 3 at a vertical start from rest whatever µ (a 0/0 limit): read peak N/W.
name: Example 2 spiral released at the top
track:
  spiral: {a: 200.0, k: 0.3}
release: {slope_deg: 90.0}
friction: {mu: 0.3}
