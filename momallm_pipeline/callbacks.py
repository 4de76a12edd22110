"""Hydra callbacks of the framework.

Wire the report into every sweep in ``conf/config.yaml``::

    hydra:
      callbacks:
        report:
          _target_: momallm_pipeline.callbacks.ReportCallback
          ignore: []          # override keys not to tell variants apart by, e.g. [seed]
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Sequence

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

log = logging.getLogger(__name__)


class ReportCallback(Callback):
    """At the end of a multirun, aggregate its sweep dir exactly as ``momallm-report`` does,
    writing results.md, results.csv and efficiency_curve.png into the sweep dir.

    ``budget`` defaults to the config's ``metrics.budget`` (else 5000 steps). A sweep whose
    report cannot be made (e.g. every job failed) logs the one-line reason instead of
    raising: the jobs' own outputs are already on disk and ``momallm-report`` can be re-run.
    """

    def __init__(self, budget: float | None = None, ignore: Sequence[str] = (), out: str | None = None) -> None:
        self.budget = budget
        self.ignore = [str(k) for k in ignore]
        self.out = out

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        from momallm_pipeline import metrics, report  # matplotlib stays unloaded until needed

        sweep_dir = Path(str(OmegaConf.select(config, "hydra.sweep.dir")))
        budget = self.budget
        if budget is None:
            budget = OmegaConf.select(config, "metrics.budget", default=metrics.DEFAULT_BUDGET)
        try:
            result = report.build_report([sweep_dir], self.out or sweep_dir, budget, self.ignore)
        except report.ReportError as exc:
            log.error("momallm-report: no sweep report: %s", exc)
            return
        for warning in result.warnings:
            log.warning("momallm-report: %s", warning)
        log.info("sweep report (%d variants): %s", len(result.variants), result.files["md"])
