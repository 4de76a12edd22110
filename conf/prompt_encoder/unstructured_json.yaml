# SayPlan-style ablation (plugins/prompt_encoder/unstructured_json.py): the scene graph as
# node-link JSON with raw ids and coordinates; same system part, history and rules.
defaults:
  - unstructured_json_schema
  - _self_
impl: unstructured_json
history_length: 5         # h: past actions shown, as for the structured prompt
decimals: 2               # coordinates (m) rounded to this many decimals
