"""Paths of data files shipped inside ``momallm_pipeline_plugins``, for configs.

A config cannot know where the package is installed, so ``conf/task/fuzzy.yaml`` writes
``${momallm_data:planner/data/fuzzy_queries.json}``; the OmegaConf resolver registered here
turns that into the absolute path of the installed file. Registration happens when a
plugin module that ships such configs is imported (at every CLI start).
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

from momallm_pipeline.errors import UserError

RESOLVER = "momallm_data"


def data_path(relative: str) -> str:
    """The absolute path of ``momallm_pipeline_plugins/<relative>``; a clear error if absent."""
    rel = str(relative).strip().lstrip("/")
    if not rel or ".." in Path(rel).parts:
        raise UserError(f"${{{RESOLVER}:{relative}}}: expected a path inside momallm_pipeline_plugins")
    path = Path(str(files("momallm_pipeline_plugins").joinpath(rel)))
    if not path.is_file():
        raise UserError(f"${{{RESOLVER}:{relative}}}: no such data file ({path})")
    return str(path)


def register_resolver() -> None:
    from omegaconf import OmegaConf

    if not OmegaConf.has_resolver(RESOLVER):
        OmegaConf.register_new_resolver(RESOLVER, data_path)


register_resolver()
