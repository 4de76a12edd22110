"""Metrics against hand-computed values (METHOD.md "Episodes and metrics")."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from momallm_pipeline import metrics
from momallm_pipeline.data import EpisodeResult


def ep(eid, success, steps, shortest=5.0, traveled=10.0, interactions=0, infeasible=0):
    return {"episode_id": eid, "success": success, "low_level_steps": steps,
            "shortest_path_length": shortest, "distance_traveled": traveled,
            "object_interactions": interactions, "infeasible_actions": infeasible}


# Four episodes, computed by hand:
#   A success l=5 p=10 k=1000 -> SPL 0.5     D success l=2 p=8 k=2500 -> SPL 0.25
#   B success l=3 p=3  k=6000 -> SPL 1.0     C failure (l unknown) p=20 -> SPL 0
MIXED = [
    ep("A", True, 1000, 5.0, 10.0, interactions=2, infeasible=1),
    ep("B", True, 6000, 3.0, 3.0, interactions=4, infeasible=0),
    ep("C", False, 10000, None, 20.0, interactions=6, infeasible=3),
    ep("D", True, 2500, 2.0, 8.0, interactions=0, infeasible=0),
]


def test_mixed_episodes_summary_in_percent():
    s = metrics.summarize(MIXED)
    assert set(metrics.SUMMARY_KEYS) <= set(s)
    assert s["episodes"] == 4 and s["successes"] == 3
    assert s["success_rate"] == pytest.approx(75.0)
    assert s["spl"] == pytest.approx(100 * (0.5 + 1.0 + 0.0 + 0.25) / 4)  # 43.75
    # Within 5000 steps only A (1000) and D (2500) succeed: (4000 + 2500) / (4 * 5000).
    assert s["auc_e"] == pytest.approx(32.5)
    assert s["object_interactions"] == pytest.approx(3.0)
    assert s["distance_traveled"] == pytest.approx(10.25)
    assert s["infeasible_actions"] == pytest.approx(1.0)
    assert s["spl_std"] == pytest.approx(100 * math.sqrt(0.13671875))
    assert s["budget"] == 5000


def test_mixed_efficiency_curve_is_right_continuous_step():
    b, e = metrics.efficiency_curve(MIXED, budgets=[0, 999, 1000, 2499, 2500, 5000, 5999, 6000, 9999])
    assert e.tolist() == [0, 0, 25, 25, 50, 50, 50, 75, 75]
    b, e = metrics.efficiency_curve(MIXED, budget=5000)
    assert b[0] == 0 and b[-1] == 5000 and len(b) == 5001
    assert e[1000] == 25 and e[999] == 0 and e[-1] == 50


def test_breakpoints_describe_the_curve_exactly():
    x, y = metrics.efficiency_breakpoints(MIXED, 5000)
    assert x.tolist() == [0, 1000, 2500, 5000]
    assert y.tolist() == [0, 25, 50, 50]


def test_no_successes():
    recs = [ep(str(i), False, 100 * i, shortest=None, traveled=float(i)) for i in range(3)]
    s = metrics.summarize(recs)
    assert s["success_rate"] == 0 and s["spl"] == 0 and s["auc_e"] == 0
    assert np.all(metrics.efficiency_curve(recs, 100)[1] == 0)
    assert s["distance_traveled"] == pytest.approx(1.0)


def test_success_at_step_zero_counts_for_the_whole_budget():
    # Target reachable without moving: l = p = 0 scores SPL 1 (documented edge case).
    alone = [ep("z", True, 0, shortest=0.0, traveled=0.0)]
    assert metrics.summarize(alone)["auc_e"] == pytest.approx(100.0)
    assert metrics.summarize(alone)["spl"] == pytest.approx(100.0)
    assert metrics.efficiency_curve(alone, 10)[1][0] == 100
    with_failure = alone + [ep("f", False, 50, shortest=None)]
    assert metrics.auc_e(with_failure) == pytest.approx(50.0)
    assert metrics.efficiency_curve(with_failure, 10)[1].tolist() == [50.0] * 11


def test_budgets_beyond_the_last_episode():
    recs = [ep("a", True, 100), ep("b", True, 300)]
    assert metrics.auc_e(recs, 1000) == pytest.approx(100 * (900 + 700) / 2000)  # 80
    assert metrics.auc_e(recs, 2000) == pytest.approx(100 * (1900 + 1700) / 4000)  # 90
    assert metrics.efficiency_curve(recs, 1000, budgets=[299, 300, 5000])[1].tolist() == [50, 100, 100]
    # A budget below every episode gives nothing.
    assert metrics.auc_e(recs, 99) == 0.0


def test_spl_with_a_detour_and_edge_cases():
    assert metrics.spl(True, 4.0, 10.0) == pytest.approx(0.4)
    # Driven less than the recorded shortest path (discretisation): capped at 1.
    assert metrics.spl(True, 5.0, 3.0) == pytest.approx(1.0)
    assert metrics.spl(False, 4.0, 4.0) == 0.0
    assert metrics.spl(False, None, 4.0) == 0.0  # a failure needs no shortest path
    assert metrics.spl(True, 0.0, 0.0) == 1.0
    assert metrics.spl(True, 0.0, 2.0) == 0.0
    vec = metrics.spl([True, True, False], [4.0, 0.0, float("nan")], [10.0, 0.0, 1.0])
    assert isinstance(vec, np.ndarray) and vec.tolist() == pytest.approx([0.4, 1.0, 0.0])
    assert isinstance(metrics.spl(True, 1.0, 2.0), float)


def test_spl_rejects_impossible_inputs():
    with pytest.raises(ValueError, match="shortest path"):
        metrics.spl(True, None, 3.0)
    with pytest.raises(ValueError, match="path driven"):
        metrics.spl(True, 3.0, -1.0)


def test_record_errors_name_the_episode_and_key():
    bad = [ep("ok", True, 10), {k: v for k, v in ep("broken", True, 10).items() if k != "low_level_steps"}]
    with pytest.raises(ValueError, match=r"episode record 1 \(episode_id 'broken'\): missing key 'low_level_steps'"):
        metrics.summarize(bad)
    with pytest.raises(ValueError, match="'distance_traveled' must be >= 0"):
        metrics.summarize([ep("n", True, 10, traveled=-1.0)])
    with pytest.raises(ValueError, match="'shortest_path_length' must be a number"):
        metrics.summarize([ep("s", True, 10, shortest=None)])
    with pytest.raises(ValueError, match="'success' must be true or false"):
        metrics.summarize([ep("t", "yes", 10)])
    with pytest.raises(ValueError, match="no episode records"):
        metrics.summarize([])
    with pytest.raises(ValueError, match="budget"):
        metrics.auc_e(MIXED, 0)


def test_episode_result_records_summarise():
    """The runner's own record format feeds the metrics unchanged."""
    res = EpisodeResult(episode_id="e0", scene="s", target="mug", seed=1, success=True,
                        spl=metrics.spl(True, 4.0, 10.0), low_level_steps=2000, high_level_steps=3,
                        distance_traveled=10.0, object_interactions=1, infeasible_actions=0,
                        shortest_path_length=4.0, termination="done", actions=[], trajectory=[(0, 0)])
    s = metrics.summarize([res.to_record()])
    assert s["spl"] == pytest.approx(40.0) and s["auc_e"] == pytest.approx(60.0)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.booleans(), st.integers(0, 400)), min_size=1, max_size=30),
       st.integers(1, 300))
def test_auc_e_equals_the_integral_of_the_curve(episodes, budget):
    """Steps are integers, so E is constant on each [b, b+1): the unit Riemann sum is exact."""
    recs = [ep(str(i), s, k) for i, (s, k) in enumerate(episodes)]
    _, e = metrics.efficiency_curve(recs, budget)
    assert metrics.auc_e(recs, budget) == pytest.approx(float(np.mean(e[:-1])))
    assert np.all(np.diff(e) >= 0) and e[-1] <= metrics.success_rate(recs)
    assert metrics.efficiency_curve(recs, budget, budgets=[401])[1][0] == metrics.success_rate(recs)
