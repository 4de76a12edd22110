"""Episode metrics as in the paper's Table I (``shared/METHOD.md``, "Episodes and metrics").

Every function takes a list of episode records: the dicts of ``episodes.jsonl`` (see
:meth:`momallm_pipeline.data.EpisodeResult.to_record`). Averages run over **all** episodes,
failures included. Rates (SR, SPL, AUC-E, the efficiency curve) are in percent, as in
Table I; interactions, distance (metres) and infeasible actions are plain per-episode means.

Definitions, with ``N`` episodes, ``S_i`` success (0/1), ``l_i`` the shortest path to the
nearest target instance, ``p_i`` the path driven (both metres), ``k_i`` the low-level steps
used and ``B`` the budget:

- SR ``= 100 * mean(S_i)``.
- SPL (Anderson et al. 2018) ``= 100 * mean(S_i * l_i / max(p_i, l_i))``. Edge case
  ``l_i = 0`` (the target was reachable without moving): the ratio is ``0 / 0`` when the
  robot also did not move; we score that as 1, because driving nothing was optimal. When
  it did move, ``0 / p_i = 0`` as the formula says. A failure scores 0 whatever ``l_i``
  is, so a failed episode may carry ``shortest_path_length = null``; a success may not.
- Efficiency curve ``E(b) = 100 * #{i : S_i = 1 and k_i <= b} / N`` for ``b`` in
  ``[0, B]``: a non-decreasing, right-continuous step function (an episode that succeeded
  after exactly ``k_i`` steps counts at ``b = k_i``). Episodes needing more than ``B``
  steps never count.
- AUC-E ``= (1 / B) * integral_0^B E(b) db``, in percent. It is computed exactly, not by
  sampling: each success with ``k_i <= B`` adds ``(B - k_i) / N`` to the integral, so
  ``AUC-E = 100 * sum_{S_i = 1, k_i <= B} (B - k_i) / (N * B)``. A success at step 0
  contributes a full ``1 / N``; budgets beyond the longest episode keep growing the area
  only because the curve stays at its final value for longer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Real
from typing import Any, Mapping, Sequence

import numpy as np

#: Default efficiency-curve / AUC-E budget in low-level steps (the paper's 5000).
DEFAULT_BUDGET: int = 5000

#: The keys ``summarize`` always returns (the ``summary.json`` contract of DESIGN.md).
SUMMARY_KEYS: tuple[str, ...] = (
    "success_rate",
    "spl",
    "auc_e",
    "object_interactions",
    "distance_traveled",
    "infeasible_actions",
    "episodes",
)

# Count fields the metrics read; each must be a finite, non-negative number.
_COUNT_FIELDS = ("low_level_steps", "object_interactions", "infeasible_actions")


def spl(success: Any, shortest: Any, traveled: Any) -> Any:
    """Per-episode SPL ``S * l / max(p, l)`` as a fraction in ``[0, 1]`` (not percent).

    Works on scalars (returns a float) and on equal-length arrays (returns an array).
    ``l = 0`` with ``p = 0`` scores 1 for a success (see the module docstring); a failure
    scores 0 and its ``shortest`` may be NaN (unknown).
    """
    s = np.asarray(success, dtype=bool)
    l = np.asarray(shortest, dtype=float)
    p = np.asarray(traveled, dtype=float)
    if np.any(~np.isfinite(p) | (p < 0)):
        raise ValueError("spl: the path driven must be finite and >= 0 metres")
    if np.any(s & (~np.isfinite(l) | (l < 0))):
        raise ValueError("spl: a success needs a finite shortest path >= 0 metres")
    l = np.where(s, l, 0.0)  # a failure's shortest path is irrelevant and may be NaN
    denom = np.maximum(p, l)
    safe = np.where(denom > 0, denom, 1.0)
    ratio = np.where(denom > 0, l / safe, 1.0)  # l = p = 0: nothing to drive, driven nothing
    out = np.where(s, ratio, 0.0)
    return float(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class EpisodeArrays:
    """The metric fields of ``N`` records as numpy columns (one entry per episode)."""

    success: np.ndarray  # (N,) bool
    shortest: np.ndarray  # (N,) float, metres; NaN where unknown (failures only)
    traveled: np.ndarray  # (N,) float, metres
    low_level_steps: np.ndarray  # (N,) float
    object_interactions: np.ndarray  # (N,) float
    infeasible_actions: np.ndarray  # (N,) float

    def __len__(self) -> int:
        return int(self.success.shape[0])


def _number(record: Mapping[str, Any], key: str, *, allow_none: bool = False) -> float:
    if key not in record:
        raise ValueError(f"missing key {key!r}")
    value = record[key]
    if value is None and allow_none:
        return math.nan
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ValueError(f"{key!r} must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value) and not (allow_none and math.isnan(value)):
        raise ValueError(f"{key!r} must be finite, got {value!r}")
    if value < 0:
        raise ValueError(f"{key!r} must be >= 0, got {value!r}")
    return value


def check_record(record: Any) -> tuple[bool, float, float, float, float, float]:
    """Validate one record and return ``(success, shortest, traveled, steps, interactions,
    infeasible)``. Raises ``ValueError`` with a one-line reason (the caller adds where)."""
    if not isinstance(record, Mapping):
        raise ValueError(f"an episode record must be a JSON object, got {type(record).__name__}")
    if "success" not in record:
        raise ValueError("missing key 'success'")
    success = record["success"]
    if not isinstance(success, bool) and success not in (0, 1):
        raise ValueError(f"'success' must be true or false, got {success!r}")
    success = bool(success)
    shortest = _number(record, "shortest_path_length", allow_none=not success)
    traveled = _number(record, "distance_traveled")
    steps, interactions, infeasible = (_number(record, k) for k in _COUNT_FIELDS)
    return success, shortest, traveled, steps, interactions, infeasible


def episode_arrays(records: Sequence[Mapping[str, Any]] | EpisodeArrays) -> EpisodeArrays:
    """Validate ``records`` once and return their metric columns.

    Raises ``ValueError`` naming the record (index and ``episode_id``) and the bad key.
    """
    if isinstance(records, EpisodeArrays):
        return records
    rows = []
    for index, record in enumerate(records):
        try:
            rows.append(check_record(record))
        except ValueError as exc:
            eid = record.get("episode_id", "?") if isinstance(record, Mapping) else "?"
            raise ValueError(f"episode record {index} (episode_id {eid!r}): {exc}") from None
    table = np.array(rows, dtype=float).reshape(len(rows), 6)
    return EpisodeArrays(
        success=table[:, 0].astype(bool),
        shortest=table[:, 1],
        traveled=table[:, 2],
        low_level_steps=table[:, 3],
        object_interactions=table[:, 4],
        infeasible_actions=table[:, 5],
    )


def _nonempty(records: Sequence[Mapping[str, Any]] | EpisodeArrays) -> EpisodeArrays:
    arrays = episode_arrays(records)
    if len(arrays) == 0:
        raise ValueError("no episode records: metrics need at least one episode")
    return arrays


def check_budget(budget: float) -> float:
    """A budget must be a positive, finite number of low-level steps."""
    if isinstance(budget, bool) or not isinstance(budget, Real) or not math.isfinite(budget) or budget <= 0:
        raise ValueError(f"budget must be a positive number of low-level steps, got {budget!r}")
    return float(budget)


def success_rate(records: Sequence[Mapping[str, Any]] | EpisodeArrays) -> float:
    """SR in percent (computed as the efficiency curve is, so ``E(inf) == SR`` exactly)."""
    a = _nonempty(records)
    return 100.0 * int(np.count_nonzero(a.success)) / len(a)


def spl_values(records: Sequence[Mapping[str, Any]] | EpisodeArrays) -> np.ndarray:
    """Per-episode SPL fractions ``(N,)`` recomputed from success, shortest path and path driven."""
    a = episode_arrays(records)
    return np.asarray(spl(a.success, a.shortest, a.traveled), dtype=float).reshape(len(a))


def mean_spl(records: Sequence[Mapping[str, Any]] | EpisodeArrays) -> float:
    """SPL in percent, averaged over all episodes."""
    return 100.0 * float(np.mean(spl_values(_nonempty(records))))


def efficiency_curve(
    records: Sequence[Mapping[str, Any]] | EpisodeArrays,
    budget: float = DEFAULT_BUDGET,
    budgets: Sequence[float] | np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The efficiency curve ``E(b)`` in percent, evaluated at ``budgets``.

    ``budgets`` defaults to every integer ``0, 1, ..., budget``; since low-level steps are
    integers, ``E`` is constant on each ``[b, b + 1)`` and these samples describe it fully.
    Returns ``(budgets, E(budgets))``; ``E`` is right-continuous (``k_i <= b`` counts).
    """
    a = _nonempty(records)
    budget = check_budget(budget)
    b = np.arange(int(math.floor(budget)) + 1, dtype=float) if budgets is None else np.asarray(budgets, float)
    done = np.sort(a.low_level_steps[a.success])
    counts = np.searchsorted(done, b, side="right")
    return b, 100.0 * counts / len(a)


def efficiency_breakpoints(
    records: Sequence[Mapping[str, Any]] | EpisodeArrays, budget: float = DEFAULT_BUDGET
) -> tuple[np.ndarray, np.ndarray]:
    """The exact step function on ``[0, budget]`` as breakpoints ``(x, y)``: ``E(b) = y[j]``
    for ``x[j] <= b < x[j + 1]``; the last point is ``(budget, E(budget))``. Plot it with
    ``drawstyle="steps-post"`` to draw the curve without sampling."""
    a = _nonempty(records)
    budget = check_budget(budget)
    done = np.sort(a.low_level_steps[a.success & (a.low_level_steps <= budget)])
    x = np.unique(np.concatenate([[0.0], done, [budget]]))
    return x, 100.0 * np.searchsorted(done, x, side="right") / len(a)


def auc_e(records: Sequence[Mapping[str, Any]] | EpisodeArrays, budget: float = DEFAULT_BUDGET) -> float:
    """AUC-E in percent: the exact area under ``E`` on ``[0, budget]``, divided by ``budget``."""
    a = _nonempty(records)
    budget = check_budget(budget)
    within = a.success & (a.low_level_steps <= budget)
    area = float(np.sum(budget - a.low_level_steps[within]))  # in (steps x episodes)
    return 100.0 * area / (len(a) * budget)


def mean_object_interactions(records: Sequence[Mapping[str, Any]] | EpisodeArrays) -> float:
    return float(np.mean(_nonempty(records).object_interactions))


def mean_distance_traveled(records: Sequence[Mapping[str, Any]] | EpisodeArrays) -> float:
    """Mean path driven per episode, in metres."""
    return float(np.mean(_nonempty(records).traveled))


def mean_infeasible_actions(records: Sequence[Mapping[str, Any]] | EpisodeArrays) -> float:
    return float(np.mean(_nonempty(records).infeasible_actions))


def summarize(records: Sequence[Mapping[str, Any]] | EpisodeArrays, budget: float = DEFAULT_BUDGET) -> dict[str, Any]:
    """Table I's metrics for a set of episodes, keyed as in ``summary.json``.

    Always has :data:`SUMMARY_KEYS`; extras: ``successes`` (count), ``spl_std`` (population
    standard deviation of per-episode SPL, percent), ``low_level_steps`` (mean over all
    episodes) and ``budget``. Raises ``ValueError`` for no records or a bad record.
    """
    a = _nonempty(records)
    budget = check_budget(budget)
    per_spl = spl_values(a)
    return {
        "success_rate": success_rate(a),
        "spl": 100.0 * float(np.mean(per_spl)),
        "auc_e": auc_e(a, budget),
        "object_interactions": mean_object_interactions(a),
        "distance_traveled": mean_distance_traveled(a),
        "infeasible_actions": mean_infeasible_actions(a),
        "episodes": len(a),
        "successes": int(np.sum(a.success)),
        "spl_std": 100.0 * float(np.std(per_spl)),
        "low_level_steps": float(np.mean(a.low_level_steps)),
        "budget": int(budget) if float(budget).is_integer() else budget,
    }
