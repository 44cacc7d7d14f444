# A real mesh cut at several heights in one run: robosuite's bottle (meshes/bottle.stl,
# its licence beside it; open at its mouth) cut across its axis at 3 heights spread over
# its length. Each cut gets a third of the contacts and is enumerated alone (a grasp
# across two planes is not planar); the grasps of all cuts are ranked together and the
# summary says which cut each top grasp lies in (RunResult.top_cuts, top_3d's "cut").
# Run: fcgrasp run examples/mesh-levels.yaml
name: mesh-levels
object:
  type: mesh-section
  file: meshes/bottle.stl
  normal: [0.0, 0.0, 1.0]
  x_axis: [1.0, 0.0, 0.0]
  levels: 3
contacts: {sampler: uniform, count: 120, seed: 0}
fans:     {builder: coulomb, friction: "1120/6351"}
rank:     {metric: epsilon, top: 5}
