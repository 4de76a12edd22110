"""A JSONL cassette of LLM calls, so sweeps can be re-run exactly and for free.

Each line is one call: its key (a sha256 of the request: backend, model, messages, sampling
parameters, the grammar and the prompt-template version), a readable copy of the request,
the tag of the step that made it, and the reply. Lines are only ever appended, under an
exclusive file lock, so parallel runs may share one cassette; on load the last line for a
key wins.

Modes (``llm.cache.mode``):

``live``          no cassette at all;
``record``        answer from the cassette when it has the call, else call the backend and
                  append the answer;
``replay``        answer from the cassette when it has the call, else call the backend
                  without recording;
``replay_strict`` answer from the cassette only; a missing call is an error naming the step.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict
from pathlib import Path
from typing import Any, Mapping, Sequence

from momallm_pipeline.hookspecs import LLMReply
from momallm_pipeline.errors import UserError

MODES = ("live", "record", "replay", "replay_strict")
CASSETTE_FORMAT = 1


class LLMCacheMiss(UserError):
    """replay_strict found no recorded reply for a call (one line, naming the step)."""


class CassetteError(UserError):
    """A cassette file is unreadable or malformed."""


def canonical_messages(messages: Sequence[Mapping[str, Any]]) -> list[dict[str, str]]:
    return [{"role": str(m["role"]), "content": str(m.get("content") or "")} for m in messages]


def request_fields(backend: str, model: str, messages: Sequence[Mapping[str, Any]], params: Mapping[str, Any],
                   template: str, grammar: str | None) -> dict[str, Any]:
    """The request as stored and hashed. The grammar enters by its sha256 (it can be long)."""
    return {
        "backend": backend,
        "model": model,
        "params": dict(sorted(params.items())),
        "template": template,
        "grammar_sha256": hashlib.sha256(grammar.encode()).hexdigest() if grammar else None,
        "messages": canonical_messages(messages),
    }


def request_key(fields: Mapping[str, Any]) -> str:
    blob = json.dumps(fields, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


def _lock(fh) -> None:
    try:
        import fcntl

        fcntl.flock(fh.fileno(), fcntl.LOCK_EX)
    except (ImportError, OSError):  # pragma: no cover - non-POSIX: appends are still line-sized
        pass


def _unlock(fh) -> None:
    try:
        import fcntl

        fcntl.flock(fh.fileno(), fcntl.LOCK_UN)
    except (ImportError, OSError):  # pragma: no cover
        pass


class Cassette:
    """The recorded calls of one file, indexed by key."""

    def __init__(self, path: str | Path, *, must_exist: bool = False) -> None:
        self.path = Path(os.path.expanduser(str(path)))
        self.entries: dict[str, dict[str, Any]] = {}
        if self.path.exists():
            self._load()
        elif must_exist:
            raise CassetteError(f"llm cache: no cassette at {self.path} (llm.cache.path)")

    def _load(self) -> None:
        with open(self.path, encoding="utf-8") as fh:
            for lineno, line in enumerate(fh, 1):
                if not line.strip():
                    continue
                try:
                    entry = json.loads(line)
                    key = entry["key"]
                    entry["reply"]["text"]
                except (json.JSONDecodeError, KeyError, TypeError) as exc:
                    raise CassetteError(f"{self.path}:{lineno}: bad cassette record "
                                        f"({type(exc).__name__}: {exc})") from exc
                self.entries[key] = entry

    def __len__(self) -> int:
        return len(self.entries)

    def get(self, key: str) -> LLMReply | None:
        entry = self.entries.get(key)
        if entry is None:
            return None
        r = entry["reply"]
        return LLMReply(text=r["text"], model=r.get("model", ""), prompt_tokens=int(r.get("prompt_tokens", 0)),
                        completion_tokens=int(r.get("completion_tokens", 0)), cost=float(r.get("cost", 0.0)),
                        latency=float(r.get("latency", 0.0)), cached=True)

    def append(self, key: str, fields: Mapping[str, Any], tag: str, reply: LLMReply) -> None:
        reply_data = asdict(reply)
        reply_data.pop("cached", None)
        entry = {"format": CASSETTE_FORMAT, "key": key, "tag": tag, "request": dict(fields), "reply": reply_data}
        line = json.dumps(entry, ensure_ascii=False, sort_keys=True) + "\n"
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with open(self.path, "a", encoding="utf-8") as fh:
            _lock(fh)
            try:
                fh.write(line)
                fh.flush()
            finally:
                _unlock(fh)
        self.entries[key] = entry

    def profiles(self) -> list[dict[str, Any]]:
        """The distinct (backend, model, params) combinations recorded, for replay."""
        seen: dict[str, dict[str, Any]] = {}
        for entry in self.entries.values():
            req = entry.get("request", {})
            prof = {"backend": req.get("backend", ""), "model": req.get("model", ""),
                    "params": req.get("params", {})}
            seen[json.dumps(prof, sort_keys=True)] = prof
        return [seen[k] for k in sorted(seen)]
