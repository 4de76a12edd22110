# Select with `momallm planner=explore_first`.
defaults:
  - explore_first_schema
  - _self_
impl: explore_first
# Prefer frontiers that lead out of the known rooms over ones inside them.
prefer_leading_out: true
