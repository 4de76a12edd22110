"""Removing API keys and other secrets from text before it reaches a log, transcript or error.

Two layers, because neither alone is enough: the literal values of secret-looking
environment variables (whatever their format), and patterns of well-known key formats
(``sk-...``, ``AIza...``, bearer tokens, ``api_key=...``) for keys that never were in
this process's environment, e.g. echoed back by a provider.
"""

from __future__ import annotations

import os
import re

REDACTED = "[REDACTED]"

#: Environment variable names whose values are treated as secrets.
_SECRET_ENV = re.compile(r"(KEY|TOKEN|SECRET|PASSWORD|PASSWD|CREDENTIALS?)$|API_?KEY|ACCESS_KEY", re.I)
_MIN_SECRET_LEN = 8

_PATTERNS = [
    re.compile(r"sk-[A-Za-z0-9_\-]{8,}"),  # OpenAI, Anthropic (sk-ant-...), many proxies
    re.compile(r"AIza[0-9A-Za-z_\-]{20,}"),  # Google
    re.compile(r"\b(?:gh[pousr]_|hf_|xox[abp]-)[A-Za-z0-9_\-]{10,}"),  # GitHub, Hugging Face, Slack
    re.compile(r"(?i)\bbearer\s+[A-Za-z0-9._~+/\-]{8,}=*"),
]
# ``api_key=...``, ``"x-api-key": "..."``, ``Authorization: ...``: keep the name, drop the value.
_ASSIGNMENT = re.compile(
    r"(?i)(\b(?:api[_-]?key|x-api-key|authorization|access[_-]?token|auth[_-]?token|secret|password)"
    r"[\"']?\s*[:=]\s*[\"']?)([^\s\"',}]{4,})"
)
# Long opaque tokens mixing letters and digits (Azure-style 32-hex keys, JWT parts). Only for
# provider error text, where no legitimate long token is expected.
_OPAQUE = re.compile(r"\b(?=[A-Za-z0-9_\-]*\d)(?=[A-Za-z0-9_\-]*[A-Za-z])[A-Za-z0-9_\-]{32,}\b")


def secret_values(environ: os._Environ | dict[str, str] | None = None) -> list[str]:
    """The values of secret-looking environment variables, longest first."""
    env = os.environ if environ is None else environ
    values = {v for k, v in env.items() if _SECRET_ENV.search(k) and len(v) >= _MIN_SECRET_LEN}
    return sorted(values, key=len, reverse=True)


def redact(text: str, *, aggressive: bool = False, environ: dict[str, str] | None = None) -> str:
    """``text`` with every secret replaced by ``[REDACTED]``.

    ``aggressive`` also removes any long opaque letter-digit token; use it on error messages
    from providers, not on prompts (which hold no such tokens but may hold ids)."""
    if not text:
        return text
    for value in secret_values(environ):
        text = text.replace(value, REDACTED)
    for pattern in _PATTERNS:
        text = pattern.sub(REDACTED, text)
    text = _ASSIGNMENT.sub(lambda m: m.group(1) + REDACTED, text)
    if aggressive:
        text = _OPAQUE.sub(REDACTED, text)
    return text
