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
  - planner: moma_llm
  - skills: default
  - llm: local
  - task: object_search
  - experiment: null
  - _self_

# The one root seed: episode sampling and every per-episode generator derive from it.
seed: 0

hydra:
  help:
    app_name: momallm
    header: |
      momallm: language-grounded interactive object search (MoMa-LLM) as pluggable stages.
      Swap a stage with GROUP=OPTION (e.g. planner=random), change a value with KEY=VALUE,
      sweep with --multirun (-m). `momallm-plugins` lists every installed stage.
    footer: |
      Outputs go to outputs/runs/ (single runs) and outputs/multirun/ (sweeps).
      Aggregate results with `momallm-report DIR...`.
    template: |
      ${hydra.help.header}
      == Configuration groups ==
      Compose your configuration from those groups (GROUP=OPTION)

      ${momallm_group_options:}

      == Config ==
      Override anything in the config (foo.bar=value)

      $CONFIG

      ${hydra.help.footer}
  run:
    dir: outputs/runs/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: outputs/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
  callbacks:
    # Every sweep (-m) ends with results.md, results.csv and efficiency_curve.png in its dir.
    report:
      _target_: momallm_pipeline.callbacks.ReportCallback
