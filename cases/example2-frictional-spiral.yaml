# Like the lecture's Example 2 (§5): a frictional log-spiral, k = cot α = 0.3 (α = 73.3°),
# released at β = 45° with µ = 0.3. The peak normal reaction is about 20 % above the
# static value (peak N/(W cos β) ≈ 1.21), and H/L = 0.34 exceeds µ = 0.3 (Heim, §2).
name: Example 2 — frictional log-spiral
track:
  spiral: {a: 200.0, k: 0.3}
release: {slope_deg: 45.0}
friction: {mu: 0.3}
sphere_radius: 2.0
