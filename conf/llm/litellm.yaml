# Any litellm model (plugins/llm/litellm.py): cloud APIs, Ollama, vLLM, llama.cpp servers.
# Keys come from the environment only (e.g. OPENAI_API_KEY); never put one in a config.
defaults:
  - litellm_schema
  - _self_
impl: litellm
model: ???                # litellm model string, required: gpt-4o, anthropic/..., openai/<name> + api_base
api_base: null            # server URL for self-hosted models, e.g. http://127.0.0.1:8000/v1
api_key_env: null         # name of an environment variable holding the key, if not the provider's standard one
temperature: 0.0          # 0 = greedy decoding
max_tokens: 256           # reply length bound, tokens
seed: 0                   # passed to providers that accept one
timeout: 60.0             # s per attempt
num_retries: 3            # extra attempts on transient errors (rate limit, timeout, 5xx)
backoff_initial: 1.0      # s before the first retry; doubles per retry
backoff_max: 30.0         # s, longest wait between retries
grammar_field: null       # request field for the GBNF grammar ("grammar" for llama.cpp servers); null: not sent
drop_params: true         # drop sampling parameters a provider refuses
mock_response: null       # answer every call with this text, no request (tests, dry runs)
cache:
  mode: live              # live | record | replay | replay_strict
  path: null              # JSONL cassette; null: <run dir>/llm_cassette.jsonl
