# @package _global_
# The paper's setup (MoMa-LLM, Table I): the LLM room classifier, the structured prompt with
# h = 5, the igibson_like test houses, 25 episodes each, and an LLM you name:
#   momallm experiment=paper llm.model=gpt-4o            (key in OPENAI_API_KEY)
#   momallm experiment=paper llm.model=openai/<name> llm.api_base=http://127.0.0.1:8000/v1
# Add llm.cache.mode=record llm.cache.path=<file> to make the sweep repeatable and free to re-run.
defaults:
  - override /room_classifier: llm
  - override /prompt_encoder: structured
  - override /planner: moma_llm
  - override /llm: litellm
  - _self_

experiment_name: paper
prompt_encoder:
  history_length: 5       # h, the number of past actions in the prompt
planner:
  max_failures_without_change: 5
llm:
  model: ???              # required: the litellm model string of the planning LLM
task:
  kind: object
  scene_set: igibson_like
  scenes: []              # every house of the split
  split: test             # Benevolence_1, Wainscott_0, Pomaria_2, Benevolence_2, Beechwood_0, Pomaria_1, Merom_1
  episodes_per_scene: 25
  max_high_level_steps: 50
