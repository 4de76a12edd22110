# Random baseline (plugins/planner/random.py): a uniformly random candidate, seeded per episode.
defaults:
  - random_schema
  - _self_
impl: random
revisit_radius: 0.75        # m; skip frontiers this close to an earlier explore target
