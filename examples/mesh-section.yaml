# A real mesh cut by a plane: robosuite's loaf of bread (meshes/bread.stl, its licence
# beside it), cut through its centre with normal z; the section loop is the outline.
# Run: fcgrasp run examples/mesh-section.yaml
name: mesh-section
object:
  type: mesh-section
  file: meshes/bread.stl
  normal: [0.0, 0.0, 1.0]
  x_axis: [1.0, 0.0, 0.0]
contacts: {sampler: uniform, count: 120, seed: 0}
fans:     {builder: coulomb, friction: "1120/6351"}
rank:     {metric: epsilon, top: 5}
