# Rooms from door-density edge cuts; objects placed in rooms by viewpoint path cost.
defaults:
  - door_density_schema
  - _self_
impl: door_density
# metres, standard deviation of the Gaussian on each seen door
door_sigma: 0.15
# dimensionless edge score above which an edge is cut (1.0 = straight through a door centre)
cut_threshold: 0.2
# metres of graph edges a component needs to count as a room
min_room_length: 1.2
# viewpoint (graph path from where it was seen) or nearest (nearest room node; ablation)
object_assignment: viewpoint
# metres; room nodes within this distance of an object are its candidates
candidate_radius: 2.5
# weight of the candidate-object distance in the viewpoint cost (1.0 = the paper's plain sum)
object_distance_weight: 1.5
# cells; smaller frontier clusters are ignored when the map state has none of its own
frontier_min_size: 4
# where an open door's Gaussian sits: doorway (found from the swung leaf's footprint) or position
door_anchor: doorway
