# The default experiment: every stage group picks one implementation.
# Swap any of them from the command line, e.g. `momallm planner=random`.
defaults:
  - momallm_root_schema
  - simulator: pybullet
  - mapper: voxel_bev
  - graph_builder: voronoi
  - room_segmenter: door_density
  - room_classifier: embedding
  - prompt_encoder: structured
  - planner: greedy
  - skills: default
  - llm: local
  - task: object_search
  - experiment: null
  - _self_

# The one root seed: episode sampling and every per-episode generator derive from it.
seed: 0

hydra:
  run:
    dir: outputs/runs/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: outputs/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
