# A two-bedroom flat: every field of the scene spec format is used once.
# Validate and draw it with:  momallm-scene plugins/simulator/data/example_spec.yaml --out /tmp/flat
name: example_flat
description: Two-bedroom flat with a hall, an open kitchen-dining pair and a walk-in closet.
seed: 7                      # recorded in the layout; the generator seed comes from the caller
door_width: 0.9              # door opening width (m)
corridor_width: 1.3          # hall width (m)
object_density: 1.0          # scales the priors' objects-per-receptacle rates
on_overflow: error           # listed furniture that does not fit: error | drop
rooms:
  - name: hall
    type: corridor
  - name: kitchen
    type: kitchen
    size: [3.6, 3.4]         # interior x, y extent (m)
    furniture: [fridge, oven, dishwasher, sink, {category: cabinet, count: 2}, kitchen_drawers, countertop]
    objects:
      - {category: mug, in: cabinet}
      - {category: apple, on: countertop, count: 2}
  - name: dining
    type: dining_room
    furniture: [dining_table, {category: chair, count: 4}, sideboard]
    fill: exact
  - name: living
    type: living_room
    size: [5.0, 4.2]
    furniture: [sofa, coffee_table, tv_stand]
    fill: priors             # the list above plus furniture sampled from the priors
  - name: master_bedroom
    type: bedroom
    furniture: [bed, nightstand, dresser]
    objects:
      - {category: book, on: nightstand}
      - {category: socks, in: dresser}
  - name: walk_in_closet
    type: closet
    furniture: [wardrobe]
  - name: kids_room
    type: childs_room        # no furniture given: sampled from the priors
  - name: bathroom
    type: bathroom
    size: [2.6, 2.4]
    furniture: [toilet, bathtub, bathroom_cabinet]
adjacency:                   # extra doors between rooms that must share a wall
  - [kitchen, dining]
  - [master_bedroom, walk_in_closet]
