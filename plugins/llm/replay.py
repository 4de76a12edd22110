"""``llm=replay llm.cache.path=<cassette.jsonl>``: answer only from recorded calls.

The same as ``llm.cache.mode=replay_strict`` on the backend that recorded the cassette, with
no backend needed: no model file, no network, no key. Which backend, model and sampling
parameters to replay is read from the cassette (``llm.source_backend`` / ``llm.model``
choose when it holds several). A call that was never recorded is an error naming the step.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Optional

from momallm_pipeline.hookspecs import LLMReply, StageImpl, hookimpl
from momallm_pipeline.errors import UserError

from momallm_pipeline_plugins.llm.base import CacheConfig, LLMBackendBase, LLMConfig
from momallm_pipeline_plugins.llm.cache import Cassette


@dataclass
class ReplayConfig(LLMConfig):
    """``cache.path`` is the cassette to replay (required). ``model`` and ``source_backend``
    pick one recorded profile when the cassette holds calls of several; empty: the only
    one. The sampling fields are ignored: the recorded ones are used."""

    impl: str = "replay"
    model: str = ""
    source_backend: Optional[str] = None
    cache: CacheConfig = field(default_factory=lambda: CacheConfig(mode="replay_strict"))


class ReplayLLM(LLMBackendBase):
    call_log_level = 10  # logging.DEBUG

    def __init__(self, config, context=None) -> None:
        if not config.cache.path:
            raise UserError("llm=replay needs the cassette to replay: pass llm.cache.path=<cassette.jsonl>")
        if config.cache.mode != "replay_strict":
            raise UserError(f"llm=replay only replays (llm.cache.mode must be replay_strict, got {config.cache.mode!r});"
                             " to record, use the recording backend with llm.cache.mode=record")
        super().__init__(config, context)
        assert self.cassette is not None
        profile = self._profile(self.cassette, config)
        self.backend_name = profile["backend"]
        self.model = profile["model"]
        self.params = dict(profile["params"])

    @staticmethod
    def _profile(cassette: Cassette, config) -> dict:
        profiles = cassette.profiles()
        if config.source_backend:
            profiles = [p for p in profiles if p["backend"] == config.source_backend]
        if config.model:
            profiles = [p for p in profiles if p["model"] == config.model]
        if len(profiles) == 1:
            return profiles[0]
        if not profiles:
            raise UserError(f"llm=replay: {cassette.path} holds no calls"
                             + (" of the chosen llm.model/llm.source_backend" if config.model or config.source_backend else ""))
        listed = "; ".join(json.dumps(p, sort_keys=True) for p in profiles)
        raise UserError(f"llm=replay: {cassette.path} holds calls of several backends/models/parameters "
                         f"({listed}); choose one with llm.source_backend and llm.model")

    def _live(self, messages, grammar, tag) -> LLMReply:  # pragma: no cover - replay_strict never calls it
        raise AssertionError("llm=replay makes no live calls")


@hookimpl
def momallm_llm_backends():
    return [StageImpl(name="replay", factory=ReplayLLM, schema=ReplayConfig,
                      description="replays recorded LLM calls from a cassette (no model, no network)")]
