# Replays recorded LLM calls only (plugins/llm/replay.py): no model, no network, no key.
# Usage: llm=replay llm.cache.path=<cassette.jsonl>
defaults:
  - replay_schema
  - _self_
impl: replay
model: ""                 # recorded model to replay; empty: the only one in the cassette
source_backend: null      # recorded backend to replay; null: the only one in the cassette
cache:
  mode: replay_strict     # fixed: a call that was not recorded is an error naming the step
  path: ???               # the cassette to replay, required
