"""What every LLM backend shares: its config schema, the cache, call logging and the hook.

A backend subclasses :class:`LLMBackendBase` and implements ``_live`` (one real call);
``complete`` adds the cassette (any backend can record and replay), per-call logging of
tokens, cost and latency, and the ``momallm_llm_call`` lifecycle hook after every call,
cached or not.
"""

from __future__ import annotations

import logging
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence

from omegaconf import MISSING

from momallm_pipeline.config import StageConfig
from momallm_pipeline.hookspecs import LLMReply
from momallm_pipeline.errors import UserError

from momallm_pipeline_plugins.common.redaction import redact
from momallm_pipeline_plugins.llm.cache import (MODES, Cassette, LLMCacheMiss, canonical_messages,
                                                request_fields, request_key)

log = logging.getLogger("momallm_pipeline_plugins.llm")
DEFAULT_CASSETTE = "llm_cassette.jsonl"


@dataclass
class CacheConfig:
    """``mode``: live | record | replay | replay_strict (see ``llm/cache.py``). ``path``: the
    JSONL cassette; empty means ``<run dir>/llm_cassette.jsonl``. Share one path across a
    sweep to make it repeatable and free when re-run."""

    mode: str = "live"
    path: Optional[str] = None


@dataclass
class LLMConfig(StageConfig):
    """Shared by every backend. ``temperature`` 0 decodes greedily; ``max_tokens`` bounds the
    reply (tokens); ``seed`` is passed to backends that sample with one; ``timeout`` is per
    call, in seconds."""

    model: str = MISSING
    temperature: float = 0.0
    max_tokens: int = 256
    seed: int = 0
    timeout: float = 60.0
    cache: CacheConfig = field(default_factory=CacheConfig)


class LLMError(UserError):
    """A backend call failed for good (bad key, unreachable server, refused request): the user
    must act. The message is one line, with secrets removed, so the CLI prints just that."""


def import_litellm():
    """litellm, imported on first use with its offline cost map (its import would otherwise
    try to download the price list) and without its debug banners on stdout."""
    os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
    import litellm

    litellm.suppress_debug_info = True
    logging.getLogger("LiteLLM").setLevel(logging.WARNING)  # its INFO lines repeat ours, per call
    if hasattr(litellm, "telemetry"):
        litellm.telemetry = False
    return litellm


def cost_of(litellm, response) -> float:
    """The call's cost in US dollars from litellm's price table; 0 for unpriced models."""
    hidden = getattr(response, "_hidden_params", None) or {}
    cost = hidden.get("response_cost")
    if cost is None:
        try:
            cost = litellm.completion_cost(completion_response=response)
        except Exception:  # noqa: BLE001 - unknown model or local server: no price
            cost = 0.0
    return float(cost or 0.0)


class LLMBackendBase:
    """``complete`` for every backend; subclasses set ``backend_name`` and write ``_live``."""

    backend_name = "base"
    call_log_level = logging.INFO
    model_hint = "<model name>"

    def __init__(self, config, context=None) -> None:
        self.config = config
        self.context = context
        from omegaconf import OmegaConf

        if OmegaConf.is_config(config) and OmegaConf.is_missing(config, "model"):
            raise UserError(f"llm={self.backend_name} needs a model: pass llm.model={self.model_hint}")
        self.model = str(config.model)
        self.params: dict[str, Any] = {"temperature": float(config.temperature),
                                       "max_tokens": int(config.max_tokens), "seed": int(config.seed)}
        self.timeout = float(config.timeout)
        self.mode = str(config.cache.mode)
        if self.mode not in MODES:
            raise UserError(f"llm.cache.mode={self.mode!r} is not one of {', '.join(MODES)}")
        self.cassette: Cassette | None = None
        if self.mode != "live":
            self.cassette = Cassette(self.cassette_path(), must_exist=self.mode == "replay_strict")

    def cassette_path(self) -> Path:
        path = self.config.cache.path
        if path:
            return Path(os.path.expanduser(str(path)))
        run_dir = getattr(self.context, "run_dir", None) or Path.cwd()
        return Path(run_dir) / DEFAULT_CASSETTE

    # -- subclass API ------------------------------------------------------------------
    def _live(self, messages: list[dict[str, str]], grammar: str | None, tag: str) -> LLMReply:
        raise NotImplementedError

    # -- the protocol ------------------------------------------------------------------
    def complete(self, messages: Sequence[Mapping[str, str]], *, grammar: str | None = None,
                 tag: str = "", template: str = "") -> LLMReply:
        msgs = canonical_messages(messages)
        fields = request_fields(self.backend_name, self.model, msgs, self.params, template, grammar)
        key = request_key(fields)
        reply = self.cassette.get(key) if self.cassette is not None else None
        if reply is None:
            if self.mode == "replay_strict":
                raise LLMCacheMiss(
                    f"llm cache miss at {tag or 'an untagged call'}: no recorded reply for key {key[:12]} "
                    f"in {self.cassette_path()} (backend {self.backend_name}, model {self.model}, "
                    f"template {template or '-'}); record it first with llm.cache.mode=record")
            start = time.perf_counter()
            reply = self._live(msgs, grammar, tag)
            if not reply.latency:
                reply.latency = time.perf_counter() - start
            if self.mode == "record" and self.cassette is not None:
                self.cassette.append(key, fields, tag, reply)
        self._log(reply, tag)
        hooks = getattr(self.context, "hooks", None)
        if hooks is not None:
            hooks.momallm_llm_call(tag=tag, messages=msgs, reply=reply, backend=self.backend_name)
        return reply

    def _log(self, reply: LLMReply, tag: str) -> None:
        if not log.isEnabledFor(self.call_log_level):
            return
        log.log(self.call_log_level, redact(
            f"llm call [{tag or '-'}] backend={self.backend_name} model={reply.model or self.model} "
            f"prompt_tokens={reply.prompt_tokens} completion_tokens={reply.completion_tokens} "
            f"cost=${reply.cost:.6f} latency={reply.latency:.2f}s{' cached' if reply.cached else ''}"))
