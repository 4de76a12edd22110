# Open-set room names from the run's LLM backend (llm=...), one cached call per changed prompt.
defaults:
  - llm_schema
  - _self_
impl: llm
# label of a room the reply does not name
fallback_label: room
# most object categories listed per room (most frequent first)
max_objects: 30
# pass a GBNF grammar of the "Room <n>: <name>" reply form to backends that support it
use_grammar: true
# whether doors are listed among a room's objects
include_doors: false
