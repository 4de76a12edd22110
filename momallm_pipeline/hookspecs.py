"""The whole extension surface of momallm-pipeline, in one file.

A plugin is any module or object with functions marked ``@hookimpl`` whose names match the
hooks below. Plugins are found through the entry-point group ``momallm_pipeline``
(built-in stages load the same way as third-party ones).

There are two kinds of hook:

* **Stage hooks** (``momallm_simulators`` ... ``momallm_llm_backends``): one per stage.
  Each returns the :class:`StageImpl` entries a plugin provides for that stage. The
  config group of the same stage selects one of them by name (``planner=greedy``). Two
  plugins may not provide the same name for one stage: a stage has a single answer.
  The object a factory builds must follow the stage's protocol below.
* **Lifecycle hooks** (``momallm_run_start`` ... ``momallm_llm_call``): observers that any
  plugin may implement (loggers, recorders, figures). Their return values are ignored.

A hookimpl may accept fewer arguments than its spec, so specs can grow without breaking
plugins. A hookimpl that names an argument the spec lacks, or a hook that does not exist,
is refused when the plugin is registered, with a message naming the plugin.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Mapping, Protocol, Sequence

import numpy as np
import pluggy

if TYPE_CHECKING:  # pragma: no cover - typing only
    from omegaconf import DictConfig

    from .data import (
        Action,
        EpisodeResult,
        EpisodeSpec,
        GroundTruth,
        MapState,
        NavGraph,
        Observation,
        Pose2D,
        SceneGraph,
        SkillResult,
        StepRecord,
    )

PROJECT = "momallm_pipeline"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


# ---------------------------------------------------------------------------------------
# What a stage hook returns
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class StageImpl:
    """One implementation of a stage.

    ``name`` is what the config selects (``impl: greedy`` in ``conf/planner/greedy.yaml``).
    ``factory(config, context)`` builds the stage object; ``config`` is the stage's config
    node and ``context`` a :class:`StageContext`. ``schema`` is a dataclass subclassing
    :class:`momallm_pipeline.config.StageConfig` that types the config file, so a wrong key
    or type fails with Hydra's message. ``oracle`` marks an implementation that may read the
    simulator's ground truth (ablations only). ``description`` is one line for
    ``momallm-plugins``.
    """

    name: str
    factory: Callable[["DictConfig", "StageContext"], Any]
    schema: type | None = None
    description: str = ""
    oracle: bool = False


@dataclass
class StageContext:
    """What a stage factory gets besides its config.

    ``stage(name)`` returns another stage of this run (built on first use), e.g.
    ``context.stage("llm")``. ``hooks`` calls lifecycle hooks (``hooks.momallm_llm_call``).
    ``run_dir`` is the run's output directory. ``ground_truth()`` is only available to
    ``oracle`` implementations.
    """

    root_config: "DictConfig"
    run_dir: Path
    hooks: Any
    stage: Callable[[str], Any]
    ground_truth: Callable[[], "GroundTruth"] | None = None
    services: dict[str, Any] = field(default_factory=dict)


# ---------------------------------------------------------------------------------------
# Stage protocols: what the factories build
# ---------------------------------------------------------------------------------------
class SimulatorBackend(Protocol):
    """An interactive apartment: renders frames, moves the robot, opens and closes things."""

    def episodes(self, task: "DictConfig", seed: int) -> list["EpisodeSpec"]:
        """The episodes of ``task`` (scene set, scenes, split, count), seeded by ``seed``."""

    def reset(self, episode: "EpisodeSpec") -> None:
        """Build (or reuse) the episode's scene and place the robot at its start."""

    def observe(self) -> "Observation":
        """Render one posed RGB-D frame with segmentation from the head camera."""

    def robot_pose(self) -> "Pose2D": ...

    def set_robot_pose(self, pose: "Pose2D", check_collision: bool = True) -> bool:
        """Move the base kinematically; False (and no move) if the pose collides."""

    def open(self, instance_id: int) -> tuple[bool, str]:
        """Open an articulated object or door within reach and in view: (success, reason)."""

    def close(self, instance_id: int) -> tuple[bool, str]:
        """Close it again: (success, reason)."""

    def ground_truth(self) -> "GroundTruth":
        """The current episode's ground truth (for evaluation only)."""

    def shutdown(self) -> None: ...


class Mapper(Protocol):
    """Fuses observations into a persistent map."""

    def reset(self, episode: "EpisodeSpec") -> None: ...

    def update(self, observation: "Observation") -> "MapState":
        """Integrate one frame incrementally and return the new state."""

    def forget_instance(self, instance_id: int) -> None:
        """Clear an instance's stale voxels after it was opened or closed."""

    @property
    def state(self) -> "MapState": ...


class GraphBuilder(Protocol):
    def build(self, map_state: "MapState") -> "NavGraph":
        """The navigation graph of the current map."""


class RoomSegmenter(Protocol):
    def segment(self, map_state: "MapState", nav_graph: "NavGraph") -> "SceneGraph":
        """Rooms, their links, objects, doors and frontiers assigned to rooms. Rooms carry
        provisional labels (``room-<id>``) until the room classifier names them."""


class RoomClassifier(Protocol):
    def reset(self, episode: "EpisodeSpec") -> None: ...

    def classify(self, scene_graph: "SceneGraph") -> Mapping[int, str]:
        """A unique label per room id (``bedroom-1``, ``bedroom-2``)."""


class PromptEncoder(Protocol):
    def encode(self, scene_graph: "SceneGraph", episode: "EpisodeSpec",
               history: Sequence["StepRecord"]) -> list[dict[str, str]]:
        """Chat messages (``{"role": ..., "content": ...}``) for one decision."""


class Planner(Protocol):
    #: When True the runner ends the episode as a success as soon as the target is seen.
    stops_when_target_seen: bool

    def reset(self, episode: "EpisodeSpec", rng: np.random.Generator) -> None: ...

    def plan(self, scene_graph: "SceneGraph", history: Sequence["StepRecord"]) -> "Action":
        """The next action. Return ``Action(name=STOP, raw=reason)`` to give up."""

    def episode_extra(self) -> dict[str, Any]:
        """Per-episode values to add to the episode record (may be empty)."""


class SkillExecutor(Protocol):
    def reset(self, episode: "EpisodeSpec") -> "SkillResult":
        """Start an episode: the first perception (e.g. a look around), with its steps."""

    def execute(self, action: "Action", scene_graph: "SceneGraph") -> "SkillResult":
        """Carry out one action; the simulator and the map change."""


class LLMBackend(Protocol):
    def complete(self, messages: Sequence[Mapping[str, str]], *, grammar: str | None = None,
                 tag: str = "", template: str = "") -> "LLMReply":
        """One chat completion. ``grammar`` is an optional GBNF grammar the reply must match
        (backends that cannot constrain ignore it). ``tag`` names the caller for logs
        and cache-miss messages (e.g. ``"episode e3 step 4 planner"``). ``template``
        (optional to implement) names the prompt template and its version, e.g.
        ``"structured-1"``; it is part of the LLM cache key, so a changed wording never
        replays an old answer. Callers check that a backend accepts it before passing it."""


@dataclass
class LLMReply:
    """One LLM answer, with accounting. ``cost`` is in US dollars, ``latency`` in seconds."""

    text: str
    model: str
    prompt_tokens: int = 0
    completion_tokens: int = 0
    cost: float = 0.0
    latency: float = 0.0
    cached: bool = False


# ---------------------------------------------------------------------------------------
# Stage hooks (one per config group that selects an implementation)
# ---------------------------------------------------------------------------------------
@hookspec
def momallm_simulators() -> Sequence[StageImpl]:
    """Simulator backends (config group ``simulator``); build :class:`SimulatorBackend`."""


@hookspec
def momallm_mappers() -> Sequence[StageImpl]:
    """Mappers (group ``mapper``); build :class:`Mapper`."""


@hookspec
def momallm_graph_builders() -> Sequence[StageImpl]:
    """Navigation-graph builders (group ``graph_builder``); build :class:`GraphBuilder`."""


@hookspec
def momallm_room_segmenters() -> Sequence[StageImpl]:
    """Room segmenters (group ``room_segmenter``); build :class:`RoomSegmenter`."""


@hookspec
def momallm_room_classifiers() -> Sequence[StageImpl]:
    """Room classifiers (group ``room_classifier``); build :class:`RoomClassifier`."""


@hookspec
def momallm_prompt_encoders() -> Sequence[StageImpl]:
    """Prompt encoders (group ``prompt_encoder``); build :class:`PromptEncoder`."""


@hookspec
def momallm_planners() -> Sequence[StageImpl]:
    """High-level planners (group ``planner``); build :class:`Planner`."""


@hookspec
def momallm_skill_executors() -> Sequence[StageImpl]:
    """Skill executors (group ``skills``); build :class:`SkillExecutor`."""


@hookspec
def momallm_llm_backends() -> Sequence[StageImpl]:
    """LLM backends (group ``llm``); build :class:`LLMBackend`."""


#: Config group -> stage hook name. The runner and ``momallm-plugins`` read this.
STAGE_HOOKS: dict[str, str] = {
    "simulator": "momallm_simulators",
    "mapper": "momallm_mappers",
    "graph_builder": "momallm_graph_builders",
    "room_segmenter": "momallm_room_segmenters",
    "room_classifier": "momallm_room_classifiers",
    "prompt_encoder": "momallm_prompt_encoders",
    "planner": "momallm_planners",
    "skills": "momallm_skill_executors",
    "llm": "momallm_llm_backends",
}


# ---------------------------------------------------------------------------------------
# Lifecycle hooks (observers)
# ---------------------------------------------------------------------------------------
@hookspec
def momallm_run_start(config: "DictConfig", run_dir: Path, plugins: Sequence[Mapping[str, str]]) -> None:
    """A run begins; ``plugins`` lists the loaded plugins with their versions."""


@hookspec
def momallm_run_end(config: "DictConfig", run_dir: Path, summary: Mapping[str, Any]) -> None:
    """A run ends (also after an interruption); ``summary`` is what ``summary.json`` holds."""


@hookspec
def momallm_episode_start(episode: "EpisodeSpec", run_dir: Path) -> None:
    """An episode begins, after the simulator was reset."""


@hookspec
def momallm_episode_end(episode: "EpisodeSpec", result: "EpisodeResult", scene_graph: "SceneGraph | None",
                        map_state: "MapState | None", ground_truth: "GroundTruth | None",
                        run_dir: Path) -> None:
    """An episode ended and its record was written. ``ground_truth`` is for evaluators and
    figures, never for planning."""


@hookspec
def momallm_step_end(episode: "EpisodeSpec", record: "StepRecord", scene_graph: "SceneGraph",
                     map_state: "MapState", run_dir: Path) -> None:
    """A high-level step finished."""


@hookspec
def momallm_llm_call(tag: str, messages: Sequence[Mapping[str, str]], reply: LLMReply,
                     backend: str) -> None:
    """An LLM backend answered (``reply.cached`` says whether it came from the cache)."""
