# Offline zero-shot room types: MiniLM embeddings of each room's object categories vote.
defaults:
  - embedding_schema
  - _self_
impl: embedding
# candidates: label (what planners see) and the description its objects are scored against
room_types:
  - {label: "kitchen", description: "a kitchen with a stove, an oven, a fridge, a sink, a dishwasher and kitchen cabinets"}
  - {label: "living room", description: "a living room with a sofa, armchairs, a coffee table and a tv"}
  - {label: "dining room", description: "a dining room with a dining table and chairs"}
  - {label: "bedroom", description: "a bedroom with a bed, a nightstand, a wardrobe and a dresser"}
  - {label: "bathroom", description: "a bathroom with a toilet, a sink, a bathtub and a shower"}
  - {label: "corridor", description: "a corridor or hallway, a passage with few objects"}
  - {label: "office", description: "an office with a desk, an office chair, a bookcase and a filing cabinet"}
  - {label: "storage room", description: "a storage room with shelves, boxes and storage cabinets"}
  - {label: "utility room", description: "a utility room with a washing machine, a clothes dryer and a laundry basket"}
  - {label: "garage", description: "a garage with a car, a workbench and a tool chest"}
  - {label: "closet", description: "a closet with a wardrobe and shelves of clothes"}
  - {label: "child's room", description: "a child's room with a crib, toys and a small bed"}
  - {label: "playroom", description: "a playroom with toys, board games, a play table and small chairs"}
  - {label: "entryway", description: "an entryway by the front door with a shoe cabinet, a coat rack and keys"}
  - {label: "exercise room", description: "an exercise room with a treadmill, an exercise bike and weights"}
  - {label: "television room", description: "a television room with a tv, a sofa and a tv stand"}
  - {label: "pantry room", description: "a pantry with shelves of food, canned food, cereal and jars"}
  - {label: "staircase", description: "a staircase with stairs and a railing"}
# label of a room with no seen objects
empty_label: corridor
# whether doors count among a room's objects (every room has them)
include_doors: false
# vote weight of small objects (kind 'object'); furniture and receptacles vote with 1
object_weight: 0.1
# softmax temperature over cosine similarities (dimensionless)
temperature: 0.05
