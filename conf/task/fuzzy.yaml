# Fuzzy search: a free-form request ("Find me something for breakfast.") instead of a
# category. Each query lists, as data, the categories that satisfy it; an episode succeeds
# when done() is called after one of them was seen. Needs an LLM planner (planner=moma_llm).
defaults:
  - task_schema
  - _self_
kind: fuzzy
fuzzy_queries: ${pkg_file:momallm_pipeline_plugins,planner/data/fuzzy_queries.json}  # JSON list of {query, accepted: [category, ...]}
scene_set: procedural          # procedural | igibson_like | files
scenes: [apartment_1]          # names in the set, or spec paths for files
split: test                    # train | test: which scenes an empty `scenes` means
episodes_per_scene: 2          # the paper uses 25
max_high_level_steps: 50       # decisions per episode
max_low_level_steps: 10000     # low-level steps per episode
