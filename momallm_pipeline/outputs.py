"""The run directory: append-only episode records, the summary, plugin metadata.

``episodes.jsonl`` is the source of truth. Each record is written with one ``write`` of a
whole line, flushed and fsynced, so a run killed at any moment keeps every finished
episode; a torn last line (the kill landed mid-write) is cut off when the file is reopened.
"""

from __future__ import annotations

import json
import logging
import os
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np

from .errors import UserError

log = logging.getLogger(__name__)

EPISODES_FILE = "episodes.jsonl"
SUMMARY_FILE = "summary.json"
PLUGINS_FILE = "plugins.json"


def to_jsonable(value: Any) -> Any:
    """Turn numpy scalars/arrays, tuples and sets into plain JSON values."""
    if isinstance(value, Mapping):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, (set, frozenset)):
        return sorted(to_jsonable(v) for v in value)
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def write_json_atomic(path: Path, data: Any) -> None:
    """Write JSON through a temporary file and rename, so readers never see half a file."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        json.dump(to_jsonable(data), fh, indent=2, sort_keys=True)
        fh.write("\n")
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def read_records(path: Path) -> list[dict[str, Any]]:
    """All complete records of an ``episodes.jsonl``; a torn last line is skipped."""
    if not path.exists():
        return []
    records = []
    lines = path.read_text(encoding="utf-8").split("\n")
    for lineno, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError as exc:
            if lineno == len(lines):  # no newline after it: the write was interrupted
                log.warning("%s:%d: ignoring a truncated last record", path, lineno)
                continue
            raise UserError(f"{path}:{lineno}: malformed episode record ({exc.msg}); "
                            "fix or remove that line to resume this run") from exc
    return records


class EpisodeLog:
    """Append-only writer of ``episodes.jsonl`` with resume support."""

    def __init__(self, run_dir: Path) -> None:
        self.path = Path(run_dir) / EPISODES_FILE
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._repair_torn_tail()
        self.records = read_records(self.path)

    def _repair_torn_tail(self) -> None:
        if not self.path.exists() or self.path.stat().st_size == 0:
            return
        data = self.path.read_bytes()
        if data.endswith(b"\n"):
            return
        cut = data.rfind(b"\n") + 1
        log.warning("%s: dropping a torn last record (%d bytes) left by an interrupted run",
                    self.path, len(data) - cut)
        with open(self.path, "r+b") as fh:
            fh.truncate(cut)

    @property
    def finished_ids(self) -> set[str]:
        return {r["episode_id"] for r in self.records}

    def append(self, record: Mapping[str, Any]) -> None:
        line = json.dumps(to_jsonable(record), sort_keys=True) + "\n"
        with open(self.path, "a", encoding="utf-8") as fh:
            fh.write(line)
            fh.flush()
            os.fsync(fh.fileno())
        self.records.append(json.loads(line))


def write_lines(path: Path, lines: Iterable[str]) -> None:
    path.write_text("".join(f"{line}\n" for line in lines), encoding="utf-8")
