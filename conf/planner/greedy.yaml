# Greedy baseline (plugins/planner/greedy.py): the cheapest candidate by path cost.
# Standing radii and cost-map weights come from the skills config, so the ranking matches
# what the skills will drive.
defaults:
  - greedy_schema
  - _self_
impl: greedy
revisit_radius: 0.75        # m; skip frontiers this close to an earlier explore target
