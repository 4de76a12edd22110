# Oracle (ablations only): each room takes the majority true room type of its graph nodes.
defaults:
  - ground_truth_schema
  - _self_
impl: ground_truth
# label of a room none of whose nodes lies inside a true room
unknown_label: room
