# MoMa-LLM planner (plugins/planner/moma_llm.py): an LLM picks object-centric actions.
defaults:
  - moma_llm_schema
  - _self_
impl: moma_llm
max_failures_without_change: 5   # failures in a row without state change that end the episode
repeat_limit: 3                  # the same command (same target and point) this many times in a row ends it
max_high_level_steps: null       # decision cap; null: task.max_high_level_steps
continue_conversation: true      # infeasible command: reply in the same conversation (false: fresh query)
grammar: true                    # pass a GBNF grammar of the graph's names (llm=local decodes under it)
grammar_text_chars: 120          # characters allowed in the Analysis and Reasoning lines under the grammar (0: command only)
explore_skip_radius: 0.5         # m; explore passes over frontiers this close to the robot or to a failed explore, while the room has others
