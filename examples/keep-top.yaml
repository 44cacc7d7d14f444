# Many contacts, only the best kept: keep: top ranks chunk by chunk and holds the top
# grasps only (docs/ranking.md); the score is a weighted sum of two metrics.
# Run: fcgrasp run examples/keep-top.yaml
name: keep-top
object:   {type: fourier, r: 1.0, cos: [0.0, 0.25, 0.0, 0.05], sin: [0.1, 0.0, 0.12]}
contacts: {sampler: random, count: 300, seed: 1}
fans:     {builder: coulomb, friction: 0.2}
rank:
  metrics: {epsilon: 1.0, triangle-area: 0.2}
  top: 10
  keep: top
