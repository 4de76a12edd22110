"""Progress display for long runs: a live bar on a terminal, one log line per episode otherwise."""

from __future__ import annotations

import logging
import sys
from typing import Any

log = logging.getLogger("momallm_pipeline.progress")


class RunProgress:
    """Shows episodes done, the current step and action. ``mode`` is auto, on or off;
    ``auto`` draws a bar only when stderr is a terminal."""

    def __init__(self, live: bool) -> None:
        self.live = live
        self._progress: Any = None
        self._task: Any = None
        self.total = 0
        self.done = 0
        self.successes = 0

    @classmethod
    def from_config(cls, mode: str) -> "RunProgress":
        mode = str(mode).lower()
        if mode not in ("auto", "on", "off"):
            raise ValueError(f"output.progress must be auto, on or off, got {mode!r}")
        live = mode == "on" or (mode == "auto" and sys.stderr.isatty())
        return cls(live)

    def __enter__(self) -> "RunProgress":
        if self.live:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self._progress = Progress(
                TextColumn("[bold]episodes"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                TextColumn("{task.fields[status]}"), transient=False,
            )
            self._progress.__enter__()
        return self

    def __exit__(self, *exc: Any) -> None:
        if self._progress is not None:
            self._progress.__exit__(*exc)
            self._progress = None

    def start(self, total: int, done: int) -> None:
        self.total, self.done = total, done
        if self._progress is not None:
            self._task = self._progress.add_task("episodes", total=total, completed=done, status="")

    def step(self, episode_id: str, step: int, call: str) -> None:
        if self._progress is not None and self._task is not None:
            self._progress.update(self._task, status=f"{episode_id} step {step}: {call}")

    def episode_done(self, result: Any) -> None:
        self.done += 1
        self.successes += int(bool(result.success))
        line = (f"episode {result.episode_id} ({self.done}/{self.total}): "
                f"{'success' if result.success else 'failure'} ({result.termination}), "
                f"{result.high_level_steps} actions, {result.low_level_steps} steps, "
                f"{result.distance_traveled:.1f} m")
        if self._progress is not None and self._task is not None:
            self._progress.update(self._task, advance=1, status="")
            self._progress.console.log(line)
        else:
            log.info(line)
