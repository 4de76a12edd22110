# Greedy baseline (plugins/planner/greedy.py): the cheapest candidate by path cost.
# Radii and costs are read from the skills config when it has them; these are fall-backs.
defaults:
  - greedy_schema
  - _self_
impl: greedy
revisit_radius: 0.75        # m; skip frontiers this close to an earlier explore target
frontier_radius: 0.4        # m; where explore would stop around a frontier
interact_radius: 1.4        # m; where go_to_and_open would stand (max distance)
interact_min_distance: 0.8  # m; ... and min distance
unexplored_cost: 5.0        # cost of an unexplored cell
lethal_radius: 0.28         # m; impassable zone around obstacles
inflation_radius: 0.4       # m; inflated zone around obstacles
inflation_cost: 100.0       # cost of an inflated cell
margin: 0.3                 # m; clearance band beyond the inflation
margin_cost: 4.0            # extra cost at the inner edge of that band
