# Embedded llama.cpp model, fully offline (plugins/llm/local.py). The default Gemma 3 270M is
# tiny and plans poorly: it is here so the pipeline runs offline. Point model_path at a
# bigger GGUF for real offline planning, or use llm=litellm.
defaults:
  - local_schema
  - _self_
impl: local
model: ""                 # name for logs and the cache key; empty: the GGUF file's name
model_path: null          # path to any GGUF file; null: the packaged Gemma 3 270M (Q4_K_M)
model_cache_dir: ~/.cache/momallm-pipeline/models  # where the packaged model is assembled once
n_threads: 1              # CPU threads used by llama.cpp
n_ctx: 8192               # context window, tokens (prompt + reply)
temperature: 0.0          # 0 = greedy decoding
max_tokens: 320           # reply bound, tokens: room for two 120-char lines (a token per digit) and the command
seed: 0                   # sampler seed
timeout: 120.0            # s per call
cache:
  mode: live              # live | record | replay | replay_strict
  path: null              # JSONL cassette; null: <run dir>/llm_cassette.jsonl
