# The navigational Voronoi graph (GVD medial axis of explored free space), sparsified.
defaults:
  - voronoi_schema
  - _self_
impl: voronoi
# metres every occupied/unexplored cell is grown by before the skeleton is taken
obstacle_inflation: 0.15
# metres of arc between resampled nodes along a chain
node_spacing: 0.6
# metres; shorter dead-end branches off a junction are pruned (thinning artefacts)
min_spur_length: 0.3
# medial_axis (distance-transform ridges, the GVD) or thin (topological thinning, faster)
skeleton: medial_axis
# all (every skeleton piece of at least min_component_length) or largest (the paper: one piece)
components: all
# metres of skeleton a piece needs to be kept when components is all
min_component_length: 1.5
