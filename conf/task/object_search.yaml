# Object search ("find a mug") on a small default set, so the offline default run is quick.
defaults:
  - task_schema
  - _self_

kind: object                 # object: find a category; fuzzy: a free-form request (task=fuzzy)
scene_set: procedural        # procedural | igibson_like | files
scenes: [apartment_1]        # names in the set (odd procedural numbers are test scenes), or spec paths for files
split: test                  # train | test: which scenes an empty `scenes` means
episodes_per_scene: 2        # the paper uses 25
episodes_file: null          # a saved episode set (JSONL) to run instead of sampling
max_episodes: null           # cap on the number of episodes (null: all)
max_high_level_steps: 50     # decisions per episode
max_low_level_steps: 10000   # low-level steps per episode (0.1 m or 10 deg each, 30 per open/close)
fuzzy_queries: null          # JSON file of {query, accepted} for kind=fuzzy
