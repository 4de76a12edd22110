# Object search ("find a mug") on a small default set, so the offline default run is quick.
defaults:
  - task_schema
  - _self_

kind: object
scene_set: procedural
scenes: [apartment_0]
split: test
episodes_per_scene: 2
max_high_level_steps: 50
max_low_level_steps: 10000
