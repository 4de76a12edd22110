# MoMa-LLM structured prompt (plugins/prompt_encoder/structured.py, paper Fig. 3).
defaults:
  - structured_schema
  - _self_
impl: structured
history_length: 5         # h: past actions shown, with outcomes, re-aligned to current rooms
near_radius: 2.5          # m; objects this close to the robot (in its room) are its surroundings
distance_thresholds: [3.0, 10.0, 20.0]   # m; path-length bin limits for the adjectives below
distance_words: [very close, near, far, distant]  # one more word than thresholds
