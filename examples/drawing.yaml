# A drawing: the outline of matplotlib's hand icon (drawings/hand.svg, its licence beside
# it), read by the vector source through trimesh.path.
# Run: fcgrasp run examples/drawing.yaml
name: drawing
object:   {type: vector, file: drawings/hand.svg, scale: 0.01}
contacts: {sampler: uniform, count: 120, seed: 0}
fans:     {builder: coulomb, friction: 10deg}   # the half-angle in degrees
rank:     {metric: epsilon, top: 5}
