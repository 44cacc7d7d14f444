# Gallery object (j): a compound mesh, pybullet_data's random_urdfs/807 (three overlapping
# convex parts, not joined), cut through its bounding-box centre with normal z: the section
# loops overlap, the outline is their union; its two bodies are one rigid object (body: all)
# Run: fcgrasp run configs/gallery/j.yaml   (picture: docs/objects.md)
name: gallery-j
object:
  type: mesh-section
  file: blob807.obj
  normal: [0.0, 0.0, 1.0]
  x_axis: [1.0, 0.0, 0.0]
  body: all
contacts:
  sampler: uniform
  count: 200
  seed: 0
fans:
  builder: coulomb
  friction: "1120/6351"
