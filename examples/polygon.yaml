# An integer polygon with a hole (a square frame) and lattice contacts: integer points and
# integer normals, so every wrench is exact (docs/objects.md, 'lattice').
# Run: fcgrasp run examples/polygon.yaml
name: polygon
object:
  type: polygon
  label: frame
  vertices: [[0, 0], [60, 0], [60, 40], [0, 40]]
  holes:
    - [[20, 10], [40, 10], [40, 30], [20, 30]]
contacts: {sampler: lattice, count: 120, seed: 0}
fans:     {builder: coulomb, friction: "1/5"}
rank:     {metric: triangle-area, top: 5}
