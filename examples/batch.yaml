# A batch template (docs/batch.md): every mesh under meshes/ through the same pipeline, each
# seen from the side (a mesh-silhouette template keeps its type for every mesh file); a file
# that fails only fails its row. The output folder is relative to where the command runs.
# Run: fcgrasp batch examples/batch.yaml        (the output folder: runs/examples)
name: meshes
object:
  type: mesh-silhouette
  normal: [1.0, 0.0, 0.0]
  x_axis: [0.0, 1.0, 0.0]
contacts: {sampler: uniform, count: 100, seed: 0}
fans:     {builder: coulomb, friction: "1120/6351"}
rank:     {metric: epsilon, top: 5}
batch:
  objects: [meshes/]
  out: runs/examples
  workers: 2
