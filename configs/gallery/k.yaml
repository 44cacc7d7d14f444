# Gallery object (k): an open mesh: pybullet_data's random_urdfs/099 with only its upward faces
# (as a scan from above captures it), seen from above: the union of the projected triangles
# Run: fcgrasp run configs/gallery/k.yaml   (picture: docs/objects.md)
name: gallery-k
object:
  type: mesh-silhouette
  file: blob099-top.obj
  normal: [0.0, 0.0, 1.0]
  x_axis: [1.0, 0.0, 0.0]
contacts:
  sampler: uniform
  count: 200
  seed: 0
fans:
  builder: coulomb
  friction: "1120/6351"
