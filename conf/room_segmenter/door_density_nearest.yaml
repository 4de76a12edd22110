# Ablation: door_density rooms, but each object goes to the room of its nearest graph node.
defaults:
  - door_density
  - _self_
object_assignment: nearest
