"""The episode runner: drives the loop of DESIGN.md and writes the run directory.

One high-level step::

    map_state   = mapper.state
    nav_graph   = graph_builder.build(map_state)
    scene_graph = room_segmenter.segment(map_state, nav_graph)   # + room_classifier labels
    action      = planner.plan(scene_graph, history)
    result      = skills.execute(action, scene_graph)

The runner knows no concrete stage: it builds whatever the config selects through the
plugin host, and tells observers what happened through the lifecycle hooks.
"""

from __future__ import annotations

import logging
import signal
import time
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Iterator, Sequence

import numpy as np
from omegaconf import DictConfig, OmegaConf

from . import metrics
from .config import check_keys
from .errors import UserError
from .data import STOP, EpisodeResult, EpisodeSpec, MapState, SceneGraph, StepRecord
from .hookspecs import STAGE_HOOKS, StageContext
from .outputs import PLUGINS_FILE, SUMMARY_FILE, EpisodeLog, write_json_atomic
from .plugins import PluginError, PluginHost
from .progress import RunProgress

log = logging.getLogger(__name__)


class StageSet:
    """The stages of one run, each built on first use from the selected implementation."""

    def __init__(self, cfg: DictConfig, host: PluginHost, run_dir: Path) -> None:
        self.cfg = cfg
        self.host = host
        self.run_dir = run_dir
        self._built: dict[str, Any] = {}
        self._building: set[str] = set()
        self.selection = {group: self.resolve(group) for group in STAGE_HOOKS}

    def resolve(self, group: str):
        node = self.cfg.get(group)
        if node is None or "impl" not in node:
            raise PluginError(f"config group {group!r} selects no implementation (missing '{group}.impl')")
        return self.host.implementation(group, str(node.impl))

    def __getitem__(self, group: str) -> Any:
        if group in self._built:
            return self._built[group]
        if group in self._building:
            raise PluginError(f"stage {group!r} needs itself while being built (a dependency cycle)")
        registered = self.selection[group]
        context = StageContext(
            root_config=self.cfg,
            run_dir=self.run_dir,
            hooks=self.host.hook,
            stage=self.__getitem__,
            ground_truth=(lambda: self["simulator"].ground_truth()) if registered.entry.oracle else None,
        )
        self._building.add(group)
        try:
            self._built[group] = registered.entry.factory(self.cfg[group], context)
        finally:
            self._building.discard(group)
        return self._built[group]

    def built(self) -> dict[str, Any]:
        return dict(self._built)

    def describe(self) -> dict[str, dict[str, str]]:
        return {group: {"impl": r.entry.name, "plugin": r.plugin.name,
                        "distribution": r.plugin.distribution, "version": r.plugin.version}
                for group, r in self.selection.items()}


@dataclass
class EpisodeTotals:
    low_level_steps: int = 0
    distance: float = 0.0
    interactions: int = 0
    infeasible: int = 0
    trajectory: list[tuple[float, float]] = field(default_factory=list)

    def add(self, result) -> None:
        self.low_level_steps += int(result.low_level_steps)
        self.distance += float(result.distance)
        self.interactions += int(result.interactions)
        self.infeasible += int(result.status == "invalid_argument")
        self.trajectory.extend((float(x), float(y)) for x, y in result.trajectory)


def target_seen(map_state: MapState, episode: EpisodeSpec) -> bool:
    accepted = set(episode.accepted_categories)
    return any(o.category in accepted for o in map_state.objects.values())


def build_scene_graph(stages: StageSet, map_state: MapState) -> SceneGraph:
    """Graph -> rooms -> labels: the scene graph a planner sees at one step."""
    nav_graph = stages["graph_builder"].build(map_state)
    scene_graph = stages["room_segmenter"].segment(map_state, nav_graph)
    labels = stages["room_classifier"].classify(scene_graph)
    rooms = {rid: replace(room, label=labels.get(rid, room.label)) for rid, room in scene_graph.rooms.items()}
    return replace(scene_graph, rooms=rooms)


class EpisodeRunner:
    """Runs one episode through the stages and returns its result."""

    def __init__(self, stages: StageSet, cfg: DictConfig, run_dir: Path, progress: RunProgress) -> None:
        self.stages = stages
        self.cfg = cfg
        self.run_dir = run_dir
        self.progress = progress
        self.hooks = stages.host.hook

    def run(self, episode: EpisodeSpec) -> tuple[EpisodeResult, SceneGraph | None, Any]:
        s = self.stages
        task = self.cfg.task
        rng = np.random.default_rng(episode.seed)
        simulator, mapper, planner, skills = s["simulator"], s["mapper"], s["planner"], s["skills"]
        simulator.reset(episode)
        ground_truth = simulator.ground_truth()
        mapper.reset(episode)
        _maybe_reset(s["room_classifier"], episode)
        planner.reset(episode, rng)
        self.hooks.momallm_episode_start(episode=episode, run_dir=self.run_dir)

        totals = EpisodeTotals(trajectory=[episode.start.xy])
        totals.add(skills.reset(episode))
        history: list[StepRecord] = []
        success, termination = False, "high_level_budget"
        for step in range(int(task.max_high_level_steps)):
            map_state = mapper.state
            if planner.stops_when_target_seen and target_seen(map_state, episode):
                success, termination = True, "target_seen"
                break
            if totals.low_level_steps >= int(task.max_low_level_steps):
                termination = "low_level_budget"
                break
            scene_graph = build_scene_graph(s, map_state)
            started = time.perf_counter()
            action = planner.plan(scene_graph, history)
            if action.name == STOP:
                termination = f"planner_stop: {action.raw or 'no reason given'}"
                break
            self.progress.step(episode.episode_id, step + 1, action.call())
            result = skills.execute(action, scene_graph)
            totals.add(result)
            record = StepRecord(step=step, action=action, result=result,
                                low_level_steps_total=totals.low_level_steps,
                                distance_total=totals.distance, robot_pose=simulator.robot_pose(),
                                seconds=time.perf_counter() - started)
            history.append(record)
            new_state = mapper.state
            if self.cfg.output.step_scene_graphs:
                step_dir = self.run_dir / "scene_graphs"
                step_dir.mkdir(exist_ok=True)
                write_json_atomic(step_dir / f"{episode.episode_id}_{step:03d}.json", scene_graph.to_node_link())
            self.hooks.momallm_step_end(episode=episode, record=record, scene_graph=scene_graph,
                                        map_state=new_state, run_dir=self.run_dir)
            if action.name == "done":
                success, termination = result.ok, "done" if result.ok else "done_without_target"
                break
        else:
            if planner.stops_when_target_seen and target_seen(mapper.state, episode):
                success, termination = True, "target_seen"

        final_state = mapper.state
        final_graph = build_scene_graph(s, final_state)
        result = self._result(episode, success, termination, totals, history, ground_truth, final_graph)
        return result, final_graph, ground_truth

    def _result(self, episode, success, termination, totals, history, ground_truth, scene_graph) -> EpisodeResult:
        from .diagnostics import compute_diagnostics

        shortest = float(ground_truth.shortest_path_length)
        # An LLM planner counts its infeasible commands itself (the paper's measure: every
        # command that could not run, including those refused before reaching the skills).
        extra = dict(_call_optional(self.stages["planner"], "episode_extra") or {})
        extra["stages"] = {g: d["impl"] for g, d in self.stages.describe().items()}
        return EpisodeResult(
            episode_id=episode.episode_id, scene=episode.scene, target=episode.target, seed=episode.seed,
            success=bool(success),
            spl=metrics.spl(bool(success), shortest, totals.distance),
            low_level_steps=totals.low_level_steps, high_level_steps=len(history),
            distance_traveled=round(totals.distance, 4), object_interactions=totals.interactions,
            infeasible_actions=int(extra.get("infeasible_actions_llm", totals.infeasible)),
            shortest_path_length=shortest,
            termination=termination, actions=[r.to_action_record() for r in history],
            trajectory=totals.trajectory,
            diagnostics=compute_diagnostics(scene_graph, ground_truth),
            extra=extra,
        )


def _maybe_reset(stage: Any, episode: EpisodeSpec) -> None:
    if hasattr(stage, "reset"):
        stage.reset(episode)


def _call_optional(obj: Any, name: str) -> Any:
    fn = getattr(obj, name, None)
    return fn() if callable(fn) else None


@contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """Treat SIGTERM like Ctrl-C, so a killed run ends through the same clean path."""

    def handler(signum, frame):  # noqa: ARG001 - signal signature
        raise KeyboardInterrupt(f"signal {signum}")

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def plan_episodes(stages: StageSet, cfg: DictConfig) -> list[EpisodeSpec]:
    """The run's episodes: from ``task.episodes_file`` or sampled by the simulator."""
    episodes = stages["simulator"].episodes(cfg.task, int(cfg.seed))
    if cfg.task.get("max_episodes") is not None:
        episodes = episodes[: int(cfg.task.max_episodes)]
    ids = [e.episode_id for e in episodes]
    if len(set(ids)) != len(ids):
        raise PluginError("the simulator produced duplicate episode ids; resume needs them unique")
    return episodes


def run(cfg: DictConfig, run_dir: Path, host: PluginHost) -> dict[str, Any]:
    """Run every unfinished episode of the task into ``run_dir`` and return the summary."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    check_keys(cfg, host)
    stages = StageSet(cfg, host, run_dir)
    write_json_atomic(run_dir / PLUGINS_FILE, {"stages": stages.describe(), "plugins": host.distinfo()})
    episode_log = EpisodeLog(run_dir)
    budget = int(cfg.metrics.budget)
    host.hook.momallm_run_start(config=cfg, run_dir=run_dir, plugins=host.distinfo())
    summary: dict[str, Any] = {}
    interrupted = False
    try:
        with terminate_as_interrupt(), RunProgress.from_config(cfg.output.progress) as progress:
            # Build every stage now, so a bad stage config fails before any episode runs. The
            # LLM is left to the stages that use it: a baseline run never loads a model.
            for group in STAGE_HOOKS:
                if group != "llm":
                    stages[group]
            episodes = plan_episodes(stages, cfg)
            planned = {e.episode_id for e in episodes}
            foreign = sorted(episode_log.finished_ids - planned)
            if foreign:
                raise UserError(
                    f"{run_dir / 'episodes.jsonl'} holds {len(foreign)} episode(s) this task does not plan "
                    f"(e.g. {foreign[0]!r}): the task changed since that run; use a new run dir")
            todo = [e for e in episodes if e.episode_id not in episode_log.finished_ids]
            if len(todo) < len(episodes):
                log.info("resuming: %d of %d episodes already finished in %s",
                         len(episodes) - len(todo), len(episodes), run_dir)
            progress.start(total=len(episodes), done=len(episodes) - len(todo))
            runner = EpisodeRunner(stages, cfg, run_dir, progress)
            for episode in todo:
                result, scene_graph, ground_truth = runner.run(episode)
                episode_log.append(result.to_record())
                summary = _summary(episode_log.records, budget, stages)
                write_json_atomic(run_dir / SUMMARY_FILE, summary)
                if cfg.output.scene_graphs and scene_graph is not None:
                    write_json_atomic(run_dir / f"scene_graph_{episode.episode_id}.json", scene_graph.to_node_link())
                host.hook.momallm_episode_end(episode=episode, result=result, scene_graph=scene_graph,
                                              map_state=scene_graph.map_state if scene_graph else None,
                                              ground_truth=ground_truth, run_dir=run_dir)
                progress.episode_done(result)
    except KeyboardInterrupt:
        interrupted = True
        log.warning("interrupted: %d finished episodes are saved in %s", len(episode_log.records), run_dir)
    finally:
        summary = _summary(episode_log.records, budget, stages)
        summary["interrupted"] = interrupted
        write_json_atomic(run_dir / SUMMARY_FILE, summary)
        if episode_log.records:
            from .report import plot_records

            plot_records(episode_log.records, run_dir / "efficiency_curve.png", budget,
                         label=str(cfg.planner.impl))
        host.hook.momallm_run_end(config=cfg, run_dir=run_dir, summary=summary)
        for stage in stages.built().values():
            _call_optional(stage, "shutdown")
    if interrupted:
        raise KeyboardInterrupt
    return summary


def _summary(records: Sequence[dict[str, Any]], budget: int, stages: StageSet) -> dict[str, Any]:
    if records:
        summary = metrics.summarize(list(records), budget=budget)
    else:  # nothing finished yet: the metric keys exist, with no value
        summary = {key: None for key in metrics.SUMMARY_KEYS} | {"episodes": 0}
    summary["stages"] = {g: d["impl"] for g, d in stages.describe().items()}
    summary["budget"] = budget
    return summary


def config_to_dict(cfg: DictConfig) -> dict[str, Any]:
    return OmegaConf.to_container(cfg, resolve=True)  # type: ignore[return-value]
