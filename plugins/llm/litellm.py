"""``llm=litellm llm.model=...``: any model litellm can reach (OpenAI, Anthropic, Azure,
Gemini, Ollama, vLLM, a llama.cpp server with ``openai/<name>`` and ``llm.api_base``).

Calls have a timeout and are retried with exponential backoff on transient errors (rate
limits, timeouts, connection and server errors). Tokens, cost and latency of every call are
logged. Keys come from the environment only (litellm reads each provider's standard
variable; ``llm.api_key_env`` names another one) and are removed from every message this
module writes.
"""

from __future__ import annotations

import logging
import os
import time
from dataclasses import dataclass
from typing import Callable, Optional

from momallm_pipeline.hookspecs import LLMReply, StageImpl, hookimpl
from momallm_pipeline.errors import UserError

from momallm_pipeline_plugins.common.redaction import redact
from momallm_pipeline_plugins.llm.base import LLMBackendBase, LLMConfig, LLMError, cost_of, import_litellm

log = logging.getLogger("momallm_pipeline_plugins.llm")

#: litellm exception classes worth another try; anything else (bad request, auth) fails at once.
RETRYABLE = ("Timeout", "RateLimitError", "APIConnectionError", "ServiceUnavailableError",
             "InternalServerError", "BadGatewayError")


@dataclass
class LitellmConfig(LLMConfig):
    """``model``: a litellm model string, required (``gpt-4o``, ``anthropic/claude-...``,
    ``ollama/llama3``, ``openai/<name>`` with ``api_base``). ``api_base``: server URL.
    ``api_key_env``: the environment variable holding the key, when it is not the
    provider's standard one (the key itself never goes in a config). ``num_retries``: extra
    attempts on transient errors, waiting ``backoff_initial`` seconds, doubling up to
    ``backoff_max``. ``grammar_field``: request-body field that carries the GBNF grammar to
    servers that accept one (``grammar`` for llama.cpp); empty: not sent. ``drop_params``:
    drop sampling parameters a provider refuses (e.g. ``seed``). ``mock_response``: answer
    every call with this text and make no request (tests, dry runs)."""

    impl: str = "litellm"
    api_base: Optional[str] = None
    api_key_env: Optional[str] = None
    num_retries: int = 3
    backoff_initial: float = 1.0
    backoff_max: float = 30.0
    grammar_field: Optional[str] = None
    drop_params: bool = True
    mock_response: Optional[str] = None


class LitellmLLM(LLMBackendBase):
    backend_name = "litellm"
    call_log_level = logging.INFO
    model_hint = "<litellm model string, e.g. gpt-4o or openai/<name> with llm.api_base>"

    def __init__(self, config, context=None, sleep: Callable[[float], None] = time.sleep) -> None:
        super().__init__(config, context)
        if not self.model or self.model == "???":
            raise UserError("llm=litellm needs a model: pass llm.model=<litellm model string>")
        if int(config.num_retries) < 0:
            raise UserError(f"llm.num_retries must be >= 0, got {config.num_retries}")
        self._sleep = sleep
        if config.api_key_env and config.mock_response is None and not os.environ.get(str(config.api_key_env)):
            raise UserError(f"llm.api_key_env names {config.api_key_env}, which is not set in the environment")

    def _request(self, messages, grammar) -> dict:
        cfg = self.config
        kwargs = dict(model=self.model, messages=messages, timeout=self.timeout, drop_params=bool(cfg.drop_params),
                      num_retries=0, max_retries=0, **self.params)
        if cfg.api_base:
            kwargs["api_base"] = str(cfg.api_base)
        if cfg.api_key_env:
            kwargs["api_key"] = os.environ.get(str(cfg.api_key_env), "")
        if grammar and cfg.grammar_field:
            kwargs["extra_body"] = {str(cfg.grammar_field): grammar}
        if cfg.mock_response is not None:
            kwargs["mock_response"] = str(cfg.mock_response)
        return kwargs

    def _live(self, messages, grammar, tag) -> LLMReply:
        litellm = import_litellm()
        kwargs = self._request(messages, grammar)
        attempts = int(self.config.num_retries) + 1
        for attempt in range(attempts):
            start = time.perf_counter()
            try:
                response = litellm.completion(**kwargs)
                break
            except Exception as exc:  # noqa: BLE001 - classified below; never re-raised with secrets
                name = type(exc).__name__
                text = redact(" ".join(str(exc).split())[:500], aggressive=True)
                if name not in RETRYABLE or attempt == attempts - 1:
                    raise LLMError(f"llm=litellm model {self.model} at {tag or '-'}: {name}: {text} "
                                   f"(attempt {attempt + 1} of {attempts})") from None
                delay = min(float(self.config.backoff_max), float(self.config.backoff_initial) * 2 ** attempt)
                log.warning(f"llm=litellm model {self.model} at {tag or '-'}: {name}: {text}; "
                            f"retry {attempt + 1} of {attempts - 1} in {delay:.1f}s")
                self._sleep(delay)
        latency = time.perf_counter() - start
        usage = getattr(response, "usage", None)
        return LLMReply(text=response.choices[0].message.content or "", model=str(response.model or self.model),
                        prompt_tokens=int(getattr(usage, "prompt_tokens", 0) or 0),
                        completion_tokens=int(getattr(usage, "completion_tokens", 0) or 0),
                        cost=cost_of(litellm, response), latency=latency)


@hookimpl
def momallm_llm_backends():
    return [StageImpl(name="litellm", factory=LitellmLLM, schema=LitellmConfig,
                      description="any litellm model (cloud APIs, Ollama, vLLM, llama.cpp servers)")]
