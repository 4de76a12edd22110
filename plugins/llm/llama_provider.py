"""llama-cpp-python behind litellm's interface, as a litellm custom provider.

Imported only when ``llm=local`` makes its first live call (it loads llama_cpp and
litellm). Models are loaded once per process and shared by every backend that asks for the
same file and thread count. A GBNF grammar arrives in ``extra_body["grammar"]`` and is
compiled once per distinct text.
"""

from __future__ import annotations

import atexit
import ctypes
import threading
from collections import OrderedDict
from pathlib import Path
from typing import Any

from momallm_pipeline_plugins.llm.base import import_litellm

PROVIDER = "momallm_local"
_GRAMMAR_CACHE_SIZE = 32

_lock = threading.RLock()
_provider = None
_log_callback = None


def _quiet_llama_logs(llama_cpp) -> None:
    """Route llama.cpp's C-side log lines (printed to stderr even with verbose=False) to
    nowhere but errors. The callback is kept alive in a module global, as ctypes requires."""
    global _log_callback
    if _log_callback is not None:
        return

    @llama_cpp.llama_log_callback
    def _callback(level, text, user_data):  # pragma: no cover - called from C
        if level >= 4:  # GGML_LOG_LEVEL_ERROR
            import sys

            sys.stderr.write(text.decode("utf-8", "replace"))

    _log_callback = _callback
    llama_cpp.llama_log_set(_log_callback, ctypes.c_void_p(0))


def _make_provider_class():
    litellm = import_litellm()
    from litellm import CustomLLM

    class LlamaCppProvider(CustomLLM):
        def __init__(self) -> None:
            super().__init__()
            self.models: dict[str, Any] = {}
            self.grammars: OrderedDict[str, Any] = OrderedDict()

        def load(self, path: Path, n_threads: int, n_ctx: int, seed: int) -> str:
            """Load (once) and return the model key to use as ``momallm_local/<key>``."""
            key = f"{path.name}@{n_threads}t{n_ctx}c{seed}s"
            with _lock:
                if key not in self.models:
                    import llama_cpp

                    _quiet_llama_logs(llama_cpp)
                    self.models[key] = llama_cpp.Llama(
                        model_path=str(path), n_threads=n_threads, n_threads_batch=n_threads,
                        n_ctx=n_ctx, seed=seed, verbose=False)
            return key

        def _grammar(self, text: str):
            from llama_cpp import LlamaGrammar

            g = self.grammars.get(text)
            if g is None:
                g = LlamaGrammar.from_string(text, verbose=False)
                self.grammars[text] = g
                while len(self.grammars) > _GRAMMAR_CACHE_SIZE:
                    self.grammars.popitem(last=False)
            else:
                self.grammars.move_to_end(text)
            return g

        def completion(self, model, messages, api_base, custom_prompt_dict, model_response, print_verbose,
                       encoding, api_key, logging_obj, optional_params, acompletion=None, litellm_params=None,
                       logger_fn=None, headers=None, timeout=None, client=None):
            llama = self.models[model]
            extra = optional_params.get("extra_body") or {}
            kwargs: dict[str, Any] = {
                "messages": messages,
                "temperature": float(optional_params.get("temperature", 0.0)),
                "max_tokens": int(optional_params.get("max_tokens", 256)),
            }
            if optional_params.get("seed") is not None:
                kwargs["seed"] = int(optional_params["seed"])
            if extra.get("grammar"):
                kwargs["grammar"] = self._grammar(extra["grammar"])
            with _lock:  # one llama context is not re-entrant
                out = llama.create_chat_completion(**kwargs)
            choice = out["choices"][0]
            model_response.choices[0].message.content = choice["message"]["content"] or ""
            model_response.choices[0].finish_reason = choice.get("finish_reason") or "stop"
            usage = out.get("usage") or {}
            model_response.usage = litellm.Usage(prompt_tokens=usage.get("prompt_tokens", 0),
                                                 completion_tokens=usage.get("completion_tokens", 0),
                                                 total_tokens=usage.get("total_tokens", 0))
            model_response.model = model
            return model_response

    return LlamaCppProvider


def _close_models() -> None:
    """Free the models before interpreter shutdown: llama_cpp's own finaliser fails once its
    module globals are gone, printing a traceback at every exit."""
    if _provider is None:
        return
    for llama in _provider.models.values():
        try:
            llama.close()
        except Exception:  # noqa: BLE001 - best effort at exit
            pass
    _provider.models.clear()


def provider():
    """The process's provider, registered in ``litellm.custom_provider_map`` on first use."""
    global _provider
    with _lock:
        if _provider is None:
            litellm = import_litellm()
            _provider = _make_provider_class()()
            atexit.register(_close_models)
            litellm.custom_provider_map = [p for p in litellm.custom_provider_map if p["provider"] != PROVIDER]
            litellm.custom_provider_map.append({"provider": PROVIDER, "custom_handler": _provider})
    return _provider
