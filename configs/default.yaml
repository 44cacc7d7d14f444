# The default pipeline: `fcgrasp run` with no argument runs this. Every default of the
# pipeline lives here: a config file's sections are merged over these (docs/config.md).
name: default
plugins: []
object:
  type: ellipse
  a: 1.0
  b: 0.6
contacts:
  sampler: uniform
  count: 200
  seed: 0
fans:
  builder: coulomb
  friction: "1120/6351"   # tan(alpha) = 1120/6351, alpha ~ 10.001 degrees (the chapter's)
closure:
  enumerator: findfg
rank:
  metric: epsilon   # Ferrari-Canny L1 (docs/ranking.md)
  top: 10
  keep: all        # all: every grasp and its score; top: only the top best (docs/ranking.md)
  chunk: 1048576   # grasps per chunk with keep: top (about 6 MB of triples, 8 MB of scores)
  options: {}      # per-metric options: {metric: {option: value}}
log:
  output: null
  force: false
  picture: true    # the log's /foxglove/picture (Pillow, about 0.1 s; docs/log-format.md)
batch:             # fcgrasp batch (docs/batch.md): its flags and run_batch's arguments win
  objects: []      # object files: globs, files or folders
  out: null        # the output folder
  executor: local
  workers: null    # null: the executor's own (the usable cores, every Ray CPU)
  timeout: null    # seconds per object; null: no limit
  max_file_mb: 512 # larger files fail their row without being read
  force: false     # run objects already ok again
  address: null    # Ray cluster (null: $FCGRASP_RAY_ADDRESS, else a local instance)
  options: {}      # the executor's options
