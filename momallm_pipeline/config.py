"""Structured-config schemas, stored in Hydra's ConfigStore before composition.

Each stage group's YAML file starts with ``defaults: [<impl>_schema, _self_]``: the schema a
plugin attached to its :class:`~momallm_pipeline.hookspecs.StageImpl`. Hydra then refuses an
unknown key or a wrong type with its own message. The root schema types the rest.
"""

from __future__ import annotations

from dataclasses import dataclass, field, is_dataclass
from typing import Any, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING


@dataclass
class StageConfig:
    """Base of every stage's schema: ``impl`` names the implementation to build."""

    impl: str = MISSING


@dataclass
class TaskConfig:
    """What to search for, where, and for how long.

    ``scene_set`` is ``procedural``, ``igibson_like`` or ``files``; ``scenes`` are names in
    the set, or spec-file paths for ``files`` (empty: every scene of the split).
    ``kind`` is ``object`` (find a category) or ``fuzzy`` (a free-form request).
    Budgets: ``max_high_level_steps`` decisions, ``max_low_level_steps`` low-level steps.
    """

    kind: str = "object"
    scene_set: str = "procedural"
    scenes: list[str] = field(default_factory=list)
    split: str = "test"
    episodes_per_scene: int = 25
    episodes_file: Optional[str] = None
    max_episodes: Optional[int] = None
    max_high_level_steps: int = 50
    max_low_level_steps: int = 10000
    fuzzy_queries: Optional[str] = None


@dataclass
class OutputConfig:
    """What the run writes besides ``episodes.jsonl`` and ``summary.json``."""

    episode_figures: bool = True
    step_figures: bool = False
    scene_graphs: bool = True
    step_scene_graphs: bool = False
    transcripts: bool = True
    progress: str = "auto"  # auto | on | off


@dataclass
class MetricsConfig:
    """``budget``: low-level steps for the efficiency curve and AUC-E."""

    budget: int = 5000


@dataclass
class RootConfig:
    simulator: Any = MISSING
    mapper: Any = MISSING
    graph_builder: Any = MISSING
    room_segmenter: Any = MISSING
    room_classifier: Any = MISSING
    prompt_encoder: Any = MISSING
    planner: Any = MISSING
    skills: Any = MISSING
    llm: Any = MISSING
    task: TaskConfig = field(default_factory=TaskConfig)
    output: OutputConfig = field(default_factory=OutputConfig)
    metrics: MetricsConfig = field(default_factory=MetricsConfig)
    seed: int = 0
    experiment_name: str = "default"


def schema_name(impl: str) -> str:
    return f"{impl}_schema"


def store_schemas(registry) -> None:
    """Put the root schema and every stage implementation's schema in Hydra's ConfigStore."""
    register_resolvers()
    cs = ConfigStore.instance()
    cs.store(name="momallm_root_schema", node=RootConfig)
    cs.store(group="task", name="task_schema", node=TaskConfig)
    for group, impls in registry.implementations.items():
        for impl in impls.values():
            schema = impl.entry.schema or StageConfig
            if not (is_dataclass(schema) and issubclass(schema, StageConfig)):
                from .plugins import PluginError

                raise PluginError(
                    f"plugin {impl.label}: {group} implementation {impl.entry.name!r} has schema "
                    f"{schema!r}, which is not a dataclass subclassing momallm_pipeline.config.StageConfig"
                )
            cs.store(group=group, name=schema_name(impl.entry.name), node=schema)


def check_keys(cfg, registry) -> None:
    """Refuse keys that no schema declares.

    Hydra's ``+key=value`` opens struct mode on purpose, so a typo such as
    ``+planner.temprature=0`` would otherwise reach the run unnoticed.
    """
    from dataclasses import fields

    from .errors import UserError

    def unknown(node, schema, where):
        allowed = {f.name for f in fields(schema)}
        extra = sorted(set(node.keys()) - allowed)
        if extra:
            raise UserError(f"config {where} has unknown key(s) {', '.join(extra)}; "
                            f"{schema.__name__} declares: {', '.join(sorted(allowed))}")

    unknown(cfg, RootConfig, "root")
    for name in ("task", "output", "metrics"):
        unknown(cfg[name], {"task": TaskConfig, "output": OutputConfig, "metrics": MetricsConfig}[name], name)
    for group, impls in registry.implementations.items():
        node = cfg.get(group)
        if node is None or node.get("impl") not in impls:
            continue
        unknown(node, impls[node.impl].entry.schema or StageConfig, group)


PKG_FILE_RESOLVER = "pkg_file"


def package_file(package: str, relative: str) -> str:
    """``${pkg_file:PACKAGE,RELATIVE}`` in a config: the absolute path of a data file shipped
    inside an installed package, since a config cannot know where packages are installed."""
    from importlib.resources import files
    from pathlib import Path

    from .errors import UserError

    where = f"${{{PKG_FILE_RESOLVER}:{package},{relative}}}"
    rel = str(relative).strip().lstrip("/")
    if not rel or ".." in Path(rel).parts:
        raise UserError(f"{where}: expected a path inside the package {package}")
    try:
        path = Path(str(files(str(package)).joinpath(rel)))
    except ModuleNotFoundError:
        raise UserError(f"{where}: no installed package {package!r}") from None
    if not path.is_file():
        raise UserError(f"{where}: no such data file ({path})")
    return str(path)


def register_resolvers() -> None:
    from omegaconf import OmegaConf

    if not OmegaConf.has_resolver(PKG_FILE_RESOLVER):
        OmegaConf.register_new_resolver(PKG_FILE_RESOLVER, package_file)
