# An open mesh seen from the side: robosuite's bottle (meshes/bottle.stl, open at its mouth,
# so a section would not close), projected along x; the outline is the union of the
# projected triangles.
# Run: fcgrasp run examples/mesh-silhouette.yaml
name: mesh-silhouette
object:
  type: mesh-silhouette
  file: meshes/bottle.stl
  normal: [1.0, 0.0, 0.0]
  x_axis: [0.0, 1.0, 0.0]
contacts: {sampler: uniform, count: 120, seed: 0}
fans:     {builder: coulomb, friction: "1120/6351"}
rank:     {metric: epsilon, top: 5}
