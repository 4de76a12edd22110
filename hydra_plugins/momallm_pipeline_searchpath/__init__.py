"""Adds third-party config groups to Hydra's search path.

A stage package declares, next to its ``momallm_pipeline`` plugin entry point, an entry
point in the group ``momallm_pipeline.conf`` whose value is an importable package holding
``<group>/<name>.yaml`` files. Its options can then be selected like built-in ones
(``planner=my_planner``) with no edit to this repository. Plugins blocked with
``MOMALLM_BLOCK_PLUGINS``, or not loaded because autoloading is off, contribute no config
either.
"""

from __future__ import annotations

from importlib import metadata

from hydra.core.config_search_path import ConfigSearchPath
from hydra.plugins.search_path_plugin import SearchPathPlugin

CONF_ENTRY_POINT_GROUP = "momallm_pipeline.conf"


class MomallmSearchPathPlugin(SearchPathPlugin):
    def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:
        from momallm_pipeline.plugins import entry_point_allowed

        for ep in sorted(metadata.entry_points(group=CONF_ENTRY_POINT_GROUP), key=lambda e: e.name):
            if not entry_point_allowed(ep):
                continue
            search_path.append(provider=f"momallm:{ep.name}", path=f"pkg://{ep.value}")
