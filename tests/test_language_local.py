"""The embedded model (llm=local) and a real OpenAI-compatible server on loopback.

Both run the packaged Gemma 3 270M on one thread. A handful of grammar-constrained decisions
must each parse into a valid, grounded action; the server is reached through llm=litellm
with an ``openai/`` model string and ``api_base``, as a user would reach vLLM or llama.cpp.
"""

from __future__ import annotations

import logging
import os
import socket
import subprocess
import sys
import time
import urllib.request
from types import SimpleNamespace

import pytest
from omegaconf import OmegaConf

import language_scenes as L
from momallm_pipeline.data import ACTION_NAMES
from momallm_pipeline.errors import UserError
from momallm_pipeline_plugins.llm import local as local_mod
from momallm_pipeline_plugins.llm.local import LocalConfig, LocalLLM, default_model_path
from momallm_pipeline_plugins.llm.litellm import LitellmConfig, LitellmLLM
from momallm_pipeline_plugins.llm.replay import ReplayConfig, ReplayLLM
from momallm_pipeline_plugins.planner.action_parser import parse_action
from momallm_pipeline_plugins.planner.grammar import build_grammar
from momallm_pipeline_plugins.prompt_encoder.structured import StructuredConfig, StructuredPromptEncoder
from momallm_pipeline_plugins.prompt_encoder.unstructured_json import (UnstructuredJsonConfig,
                                                                       UnstructuredJsonPromptEncoder)

LOOPBACK_KEY = "sk-loopback-test-key-9f8e7d6c5b4a3210"


def make(schema, **values):
    return OmegaConf.merge(OmegaConf.structured(schema), values)


def ctx(tmp_path):
    return SimpleNamespace(run_dir=tmp_path, hooks=None)


def decisions():
    """(scene graph, episode, history, encoder) for a handful of decisions."""
    structured = StructuredPromptEncoder(OmegaConf.structured(StructuredConfig()))
    unstructured = UnstructuredJsonPromptEncoder(OmegaConf.structured(UnstructuredJsonConfig()))
    return [
        (L.apartment(), L.episode(), L.history(), structured),
        (L.start_scene(), L.fuzzy_episode(), [], structured),
        (L.start_scene(), L.episode(), [], unstructured),
    ]


def assert_valid(reply_text, sg):
    action = parse_action(reply_text, sg)
    assert action.invalid_reason is None, (reply_text, action.invalid_reason)
    assert action.name in ACTION_NAMES
    if action.name != "done":
        assert action.target_id is not None
    return action


@pytest.fixture(scope="module")
def gemma_path(tmp_path_factory):
    return default_model_path(os.path.expanduser(LocalConfig().model_cache_dir))


def test_every_grammar_constrained_local_decision_is_a_valid_action(tmp_path, caplog, monkeypatch):
    monkeypatch.setattr(local_mod, "_warned", False)
    with caplog.at_level(logging.WARNING, logger="momallm_pipeline_plugins.llm"):
        llm = LocalLLM(make(LocalConfig), ctx(tmp_path))
    assert any("tiny model that plans poorly" in r.getMessage() for r in caplog.records)
    for sg, ep, hist, encoder in decisions():
        grammar = build_grammar(sg, fuzzy=ep.query is not None)
        reply = llm.complete(encoder.encode(sg, ep, hist), grammar=grammar, tag="local test")
        assert reply.prompt_tokens > 0 and reply.completion_tokens > 0 and reply.cost == 0.0
        assert_valid(reply.text, sg)


def test_local_record_then_llm_replay_reproduces_the_reply(tmp_path):
    cassette = tmp_path / "c.jsonl"
    sg, ep, hist, encoder = decisions()[1]
    msgs, grammar = encoder.encode(sg, ep, hist), build_grammar(sg, fuzzy=True)
    rec = LocalLLM(make(LocalConfig, cache={"mode": "record", "path": str(cassette)}), ctx(tmp_path))
    first = rec.complete(msgs, grammar=grammar, tag="step 1", template=encoder.version)
    rep = ReplayLLM(make(ReplayConfig, cache={"path": str(cassette)}), ctx(tmp_path))
    assert rep.backend_name == "local" and rep.model == "gemma-3-270m-q4_k_m.gguf"
    again = rep.complete(msgs, grammar=grammar, tag="step 1", template=encoder.version)
    assert again.text == first.text and again.cached


def test_a_missing_model_file_is_a_clear_error(tmp_path):
    with pytest.raises(UserError, match=r"llm.model_path: no GGUF file at .*nope.gguf"):
        LocalLLM(make(LocalConfig, model_path=str(tmp_path / "nope.gguf")), ctx(tmp_path))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture()
def llama_server(gemma_path, tmp_path):
    port = _free_port()
    log_path = tmp_path / "server.log"  # a file, not a pipe: a full pipe would block the server
    log_file = open(log_path, "wb")
    proc = subprocess.Popen(
        [sys.executable, "-m", "llama_cpp.server", "--model", str(gemma_path), "--host", "127.0.0.1",
         "--port", str(port), "--n_threads", "1", "--n_threads_batch", "1", "--n_ctx", "4096",
         "--model_alias", "gemma-3-270m", "--verbose", "False"],
        stdout=log_file, stderr=subprocess.STDOUT, env={**os.environ, "OPENBLAS_NUM_THREADS": "1"})
    base = f"http://127.0.0.1:{port}/v1"
    direct = urllib.request.build_opener(urllib.request.ProxyHandler({}))  # loopback: never via a proxy
    try:
        deadline = time.monotonic() + 90
        while True:
            if proc.poll() is not None:
                raise RuntimeError(f"llama_cpp.server exited: {log_path.read_text(errors='replace')[-2000:]}")
            try:
                with direct.open(f"{base}/models", timeout=2) as resp:
                    if resp.status == 200:
                        break
            except OSError:
                pass
            if time.monotonic() > deadline:
                raise RuntimeError("llama_cpp.server did not become ready in 90 s")
            time.sleep(0.5)
        yield base
    finally:
        proc.kill()
        proc.wait(timeout=30)
        log_file.close()


def test_litellm_reaches_a_real_openai_compatible_server_on_loopback(llama_server, tmp_path, monkeypatch, caplog):
    monkeypatch.setenv("MOMALLM_LOOPBACK_KEY", LOOPBACK_KEY)
    llm = LitellmLLM(make(LitellmConfig, model="openai/gemma-3-270m", api_base=llama_server,
                          api_key_env="MOMALLM_LOOPBACK_KEY", grammar_field="grammar", max_tokens=160,
                          num_retries=0), ctx(tmp_path))
    with caplog.at_level(logging.DEBUG):
        for sg, ep, hist, encoder in decisions()[1:2]:
            reply = llm.complete(encoder.encode(sg, ep, hist), grammar=build_grammar(sg, fuzzy=ep.query is not None),
                                 tag="loopback")
            assert reply.prompt_tokens > 0 and reply.latency > 0
            assert_valid(reply.text, sg)  # the server decoded under our grammar
    assert all(LOOPBACK_KEY not in r.getMessage() for r in caplog.records)
