"""LLM backends: the cassette cache, replay, the litellm path (mock responses, retries) and
key redaction. No network: litellm answers with ``mock_response`` or a patched call."""

from __future__ import annotations

import json
import logging
from pathlib import Path
from types import SimpleNamespace

import pytest
from omegaconf import OmegaConf

from momallm_pipeline.hookspecs import LLMReply
from momallm_pipeline_plugins.common.redaction import REDACTED, redact
from momallm_pipeline_plugins.llm.base import LLMBackendBase, LLMConfig, LLMError, import_litellm
from momallm_pipeline_plugins.llm.cache import CassetteError, LLMCacheMiss
from momallm_pipeline_plugins.llm.litellm import LitellmConfig, LitellmLLM
from momallm_pipeline_plugins.llm.replay import ReplayConfig, ReplayLLM

FAKE_KEY = "sk-momallm-test-0123456789abcdefDEADBEEF"
MESSAGES = [{"role": "system", "content": "You are a robot."}, {"role": "user", "content": "Find a mug."}]


class Hooks:
    def __init__(self) -> None:
        self.calls: list[dict] = []

    def momallm_llm_call(self, **kwargs) -> None:
        self.calls.append(kwargs)


def context(tmp_path: Path) -> SimpleNamespace:
    return SimpleNamespace(run_dir=tmp_path, hooks=Hooks())


class CountingBackend(LLMBackendBase):
    """A live backend whose every answer differs, to prove replays never reach it."""

    backend_name = "counting"

    def __init__(self, config, context=None) -> None:
        super().__init__(config, context)
        self.live_calls = 0

    def _live(self, messages, grammar, tag):
        self.live_calls += 1
        return LLMReply(text=f"answer {self.live_calls} to {messages[-1]['content']}", model=self.model,
                        prompt_tokens=10 + self.live_calls, completion_tokens=3, cost=0.01)


def make(schema, **values):
    """A typed config node like Hydra builds it: the schema's defaults merged with values."""
    return OmegaConf.merge(OmegaConf.structured(schema), values)


def config(mode: str, path: Path, **kw):
    return make(LLMConfig, impl="counting", model="m1", cache={"mode": mode, "path": str(path)}, **kw)


def test_record_then_replay_strict_gives_identical_replies_without_live_calls(tmp_path):
    cassette = tmp_path / "c.jsonl"
    rec = CountingBackend(config("record", cassette), context(tmp_path))
    prompts = [MESSAGES, MESSAGES + [{"role": "assistant", "content": "x"}, {"role": "user", "content": "again"}]]
    first = [rec.complete(m, tag=f"step {k}", template="t1") for k, m in enumerate(prompts)]
    again = rec.complete(prompts[0], tag="step 0 again", template="t1")  # record: a hit is not re-asked
    assert rec.live_calls == 2 and again.cached and again.text == first[0].text
    assert len(cassette.read_text().splitlines()) == 2

    ctx = context(tmp_path)
    rep = CountingBackend(config("replay_strict", cassette), ctx)
    replies = [rep.complete(m, tag=f"step {k}", template="t1") for k, m in enumerate(prompts)]
    assert rep.live_calls == 0
    assert [r.text for r in replies] == [r.text for r in first]
    assert [(r.prompt_tokens, r.completion_tokens, r.cost) for r in replies] == [
        (r.prompt_tokens, r.completion_tokens, r.cost) for r in first]
    assert all(r.cached for r in replies)
    assert [c["tag"] for c in ctx.hooks.calls] == ["step 0", "step 1"]  # the hook fires for cached calls too
    assert ctx.hooks.calls[0]["backend"] == "counting" and ctx.hooks.calls[0]["reply"].cached


def test_replay_strict_miss_names_the_step(tmp_path):
    cassette = tmp_path / "c.jsonl"
    CountingBackend(config("record", cassette), context(tmp_path)).complete(MESSAGES, tag="s", template="t1")
    rep = CountingBackend(config("replay_strict", cassette), context(tmp_path))
    with pytest.raises(LLMCacheMiss, match=r"llm cache miss at episode e3 step 4 planner: no recorded reply"):
        rep.complete(MESSAGES, tag="episode e3 step 4 planner", template="t2")  # template changed
    with pytest.raises(CassetteError, match="no cassette at"):
        CountingBackend(config("replay_strict", tmp_path / "missing.jsonl"), context(tmp_path))


@pytest.mark.parametrize("change", ["messages", "template", "grammar", "temperature", "model"])
def test_cache_key_covers_every_request_field(tmp_path, change):
    cassette = tmp_path / "c.jsonl"
    CountingBackend(config("record", cassette), context(tmp_path)).complete(MESSAGES, template="t1", grammar="g")
    kwargs = dict(template="t1", grammar="g")
    msgs, cfg = MESSAGES, config("replay", cassette)
    if change == "messages":
        msgs = MESSAGES[:1] + [{"role": "user", "content": "Find a cup."}]
    elif change in ("template", "grammar"):
        kwargs[change] = "other"
    elif change == "temperature":
        cfg = config("replay", cassette, temperature=0.7)
    else:
        cfg = OmegaConf.merge(cfg, {"model": "m2"})
    backend = CountingBackend(cfg, context(tmp_path))
    reply = backend.complete(msgs, **kwargs)
    assert not reply.cached and backend.live_calls == 1  # replay mode: a miss goes live ...
    assert len(Path(cassette).read_text().splitlines()) == 1  # ... and is not recorded


def test_bad_mode_and_bad_cassette_are_one_line_errors(tmp_path):
    with pytest.raises(ValueError, match=r"llm.cache.mode='tape' is not one of live, record, replay, replay_strict"):
        CountingBackend(config("tape", tmp_path / "c.jsonl"), context(tmp_path))
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"key": "k", "reply": {"text": "x"}}\nnot json\n')
    with pytest.raises(CassetteError, match=r"bad.jsonl:2: bad cassette record"):
        CountingBackend(config("replay", bad), context(tmp_path))


def test_default_cassette_lives_in_the_run_dir(tmp_path):
    cfg = make(LLMConfig, impl="counting", model="m1", cache={"mode": "record"})
    CountingBackend(cfg, context(tmp_path)).complete(MESSAGES)
    assert (tmp_path / "llm_cassette.jsonl").is_file()


# -- llm=replay -----------------------------------------------------------------------------
def test_replay_backend_reads_backend_model_and_params_from_the_cassette(tmp_path):
    cassette = tmp_path / "c.jsonl"
    rec = CountingBackend(config("record", cassette, temperature=0.3, max_tokens=77), context(tmp_path))
    recorded = rec.complete(MESSAGES, tag="s1", template="t", grammar="root ::= \"x\"")
    rep = ReplayLLM(make(ReplayConfig, cache={"path": str(cassette)}), context(tmp_path))
    assert (rep.backend_name, rep.model, rep.params["temperature"], rep.params["max_tokens"]) == ("counting", "m1", 0.3, 77)
    assert rep.complete(MESSAGES, tag="s1", template="t", grammar="root ::= \"x\"").text == recorded.text
    with pytest.raises(LLMCacheMiss, match="at s2"):
        rep.complete(MESSAGES, tag="s2", template="t")  # no grammar: another request


def test_replay_backend_needs_a_cassette_and_one_profile(tmp_path):
    with pytest.raises(ValueError, match="llm=replay needs the cassette"):
        ReplayLLM(make(ReplayConfig), context(tmp_path))
    cassette = tmp_path / "c.jsonl"
    CountingBackend(config("record", cassette), context(tmp_path)).complete(MESSAGES)
    CountingBackend(OmegaConf.merge(config("record", cassette), {"model": "m2"}), context(tmp_path)).complete(MESSAGES)
    with pytest.raises(ValueError, match="several backends/models"):
        ReplayLLM(make(ReplayConfig, cache={"path": str(cassette)}), context(tmp_path))
    rep = ReplayLLM(make(ReplayConfig, model="m2", cache={"path": str(cassette)}), context(tmp_path))
    assert rep.complete(MESSAGES).text.startswith("answer 1")


# -- llm=litellm ----------------------------------------------------------------------------
def litellm_backend(tmp_path, sleeps=None, **kw) -> LitellmLLM:
    cfg = make(LitellmConfig, **{"model": "gpt-4o-mini", **kw})
    return LitellmLLM(cfg, context(tmp_path), sleep=(sleeps.append if sleeps is not None else lambda s: None))


def test_litellm_mock_response_reports_tokens_cost_and_latency(tmp_path, caplog):
    backend = litellm_backend(tmp_path, mock_response="Analysis: a\nReasoning: b\nCommand: done()")
    with caplog.at_level(logging.INFO, logger="momallm_pipeline_plugins.llm"):
        reply = backend.complete(MESSAGES, tag="episode e1 step 1 planner")
    assert reply.text.endswith("Command: done()")
    assert reply.prompt_tokens > 0 and reply.completion_tokens > 0
    assert reply.cost > 0  # gpt-4o-mini is in litellm's bundled price table
    assert reply.latency >= 0 and not reply.cached
    line = next(r.getMessage() for r in caplog.records if "llm call" in r.getMessage())
    assert "[episode e1 step 1 planner] backend=litellm model=gpt-4o-mini" in line
    assert f"prompt_tokens={reply.prompt_tokens}" in line and "cost=$" in line and "latency=" in line
    hook = backend.context.hooks.calls[0]
    assert hook["tag"] == "episode e1 step 1 planner" and hook["reply"] is reply


def test_litellm_retries_transient_errors_with_backoff(tmp_path, monkeypatch):
    litellm = import_litellm()
    real = litellm.completion
    attempts = []

    def flaky(**kwargs):
        attempts.append(kwargs)
        if len(attempts) < 3:
            raise litellm.RateLimitError(message="slow down", llm_provider="openai", model="gpt-4o-mini")
        return real(**{**kwargs, "mock_response": "Command: done()"})

    monkeypatch.setattr(litellm, "completion", flaky)
    sleeps: list[float] = []
    backend = litellm_backend(tmp_path, sleeps, num_retries=3, backoff_initial=0.5, backoff_max=0.8)
    assert backend.complete(MESSAGES).text == "Command: done()"
    assert sleeps == [0.5, 0.8]  # doubling, capped at backoff_max
    assert attempts[0]["timeout"] == 60.0 and attempts[0]["num_retries"] == 0

    attempts.clear()
    sleeps.clear()
    backend = litellm_backend(tmp_path, sleeps, num_retries=1)
    with pytest.raises(LLMError, match=r"RateLimitError: .*slow down.* \(attempt 2 of 2\)"):
        backend.complete(MESSAGES, tag="s9")
    assert len(attempts) == 2 and sleeps == [1.0]


def test_litellm_keys_never_reach_errors_or_logs(tmp_path, monkeypatch, caplog):
    litellm = import_litellm()
    monkeypatch.setenv("MOMALLM_TEST_API_KEY", FAKE_KEY)
    seen = {}

    def refuse(**kwargs):
        seen.update(kwargs)
        raise litellm.AuthenticationError(message=f"Incorrect API key provided: {kwargs['api_key']}. "
                                                  f"Authorization: Bearer {kwargs['api_key']}",
                                          llm_provider="openai", model="gpt-4o-mini")

    monkeypatch.setattr(litellm, "completion", refuse)
    sleeps: list[float] = []
    backend = litellm_backend(tmp_path, sleeps, api_key_env="MOMALLM_TEST_API_KEY")
    with caplog.at_level(logging.DEBUG):
        with pytest.raises(LLMError) as err:
            backend.complete(MESSAGES, tag="s1")
    assert seen["api_key"] == FAKE_KEY  # the key was used ...
    assert FAKE_KEY not in str(err.value) and REDACTED in str(err.value)  # ... and never shown
    assert err.value.__cause__ is None and err.value.__suppress_context__  # no chained original
    assert sleeps == []  # authentication errors are not retried
    assert all(FAKE_KEY not in r.getMessage() for r in caplog.records)
    assert FAKE_KEY not in json.dumps(OmegaConf.to_container(backend.config))


def test_litellm_needs_a_model_and_an_existing_key_variable(tmp_path, monkeypatch):
    with pytest.raises(ValueError, match="llm=litellm needs a model"):
        litellm_backend(tmp_path, model="???")
    monkeypatch.delenv("MOMALLM_NOT_SET_KEY", raising=False)
    with pytest.raises(ValueError, match="MOMALLM_NOT_SET_KEY, which is not set"):
        litellm_backend(tmp_path, api_key_env="MOMALLM_NOT_SET_KEY")


def test_litellm_record_and_replay_strict_through_the_cache(tmp_path):
    cassette = tmp_path / "c.jsonl"
    rec = litellm_backend(tmp_path, mock_response="Command: explore(kitchen)", cache={"mode": "record", "path": str(cassette)})
    first = rec.complete(MESSAGES, tag="a", template="structured-1")
    rep = litellm_backend(tmp_path, mock_response="Command: SOMETHING ELSE", cache={"mode": "replay_strict", "path": str(cassette)})
    again = rep.complete(MESSAGES, tag="a", template="structured-1")
    assert again.text == first.text and again.cached
    assert FAKE_KEY not in cassette.read_text()


# -- redaction ------------------------------------------------------------------------------
@pytest.mark.parametrize("text", [
    f"error: key {FAKE_KEY} refused",
    "sk-ant-api03-abcdefghijklmnopqrstuvwxyz0123456789",
    "Authorization: Bearer abcdefghijklmnopqrstuvwxyz123456",
    'headers {"x-api-key": "zzzzSECRETzzzz"}',
    "api_key=hunter2hunter2",
    "AIzaSyA1234567890abcdefghijklmnopqrstu",
])
def test_redact_removes_key_like_strings(text):
    out = redact(text, aggressive=True)
    assert REDACTED in out
    for secret in (FAKE_KEY, "abcdefghijklmnopqrstuvwxyz", "zzzzSECRETzzzz", "hunter2hunter2", "AIzaSy"):
        assert secret not in out


def test_redact_removes_secret_environment_values_of_any_shape():
    env = {"MY_SERVICE_TOKEN": "plain-words-but-secret", "HOME": "/root", "SHORT_KEY": "abc"}
    out = redact("token plain-words-but-secret at /root abc", environ=env)
    assert out == f"token {REDACTED} at /root abc"
    assert redact("navigate(kitchen, table)") == "navigate(kitchen, table)"  # prompts stay intact
