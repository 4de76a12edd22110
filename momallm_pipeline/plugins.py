"""Loading plugins through entry points, validating them, and indexing stage implementations.

Environment variables (in the spirit of pytest's):

``MOMALLM_DISABLE_PLUGIN_AUTOLOAD=1``
    Load only the plugins of momallm-pipeline itself, plus those named in
    ``MOMALLM_PLUGINS``. Keeps runs hermetic.
``MOMALLM_PLUGINS=name,...``
    Entry-point names to load even when autoloading is off.
``MOMALLM_BLOCK_PLUGINS=name,...``
    Entry-point names never to load (built-in ones included).
"""

from __future__ import annotations

import difflib
import os
from dataclasses import dataclass
from importlib import metadata
from typing import Any, Iterable

import pluggy

from . import hookspecs
from .hookspecs import PROJECT, STAGE_HOOKS, StageImpl

ENTRY_POINT_GROUP = "momallm_pipeline"
OWN_DISTRIBUTION = "momallm-pipeline"
DISABLE_AUTOLOAD_ENV = "MOMALLM_DISABLE_PLUGIN_AUTOLOAD"
EXTRA_PLUGINS_ENV = "MOMALLM_PLUGINS"
BLOCK_ENV = "MOMALLM_BLOCK_PLUGINS"


class PluginError(RuntimeError):
    """A plugin is broken or a stage selection is impossible. The message is one line."""


@dataclass(frozen=True)
class LoadedPlugin:
    name: str
    distribution: str
    version: str
    module: str

    @property
    def label(self) -> str:
        return f"{self.name!r} (distribution {self.distribution} {self.version})"

    def as_dict(self) -> dict[str, str]:
        return {"name": self.name, "distribution": self.distribution, "version": self.version,
                "module": self.module}


@dataclass(frozen=True)
class RegisteredImpl:
    entry: StageImpl
    plugin: LoadedPlugin

    @property
    def label(self) -> str:
        return self.plugin.label


def _env_list(name: str) -> list[str]:
    return [p.strip() for p in os.environ.get(name, "").split(",") if p.strip()]


def _truthy(name: str) -> bool:
    return os.environ.get(name, "").strip().lower() not in ("", "0", "false", "no")


def entry_point_allowed(ep: metadata.EntryPoint) -> bool:
    """Whether the environment lets this entry point load (blocking and autoload rules)."""
    if ep.name in _env_list(BLOCK_ENV):
        return False
    dist = ep.dist.name if ep.dist is not None else "?"
    if _truthy(DISABLE_AUTOLOAD_ENV) and dist != OWN_DISTRIBUTION:
        return ep.name in _env_list(EXTRA_PLUGINS_ENV)
    return True


class PluginHost:
    """The pluggy manager plus what we learned while loading: distributions and stage impls."""

    def __init__(self) -> None:
        self.pm = pluggy.PluginManager(PROJECT)
        self.pm.add_hookspecs(hookspecs)
        self.loaded: dict[str, LoadedPlugin] = {}
        self.blocked: list[str] = []
        self.implementations: dict[str, dict[str, RegisteredImpl]] = {g: {} for g in STAGE_HOOKS}

    @property
    def hook(self):
        return self.pm.hook

    # -- loading ---------------------------------------------------------------------
    def load_entry_points(self, entry_points: Iterable[metadata.EntryPoint] | None = None) -> None:
        """Load and register every plugin of the entry-point group, honouring the env vars."""
        if entry_points is None:
            entry_points = metadata.entry_points(group=ENTRY_POINT_GROUP)
        self.blocked = _env_list(BLOCK_ENV)
        for name in self.blocked:
            self.pm.set_blocked(name)
        for ep in sorted(entry_points, key=lambda e: e.name):
            if not entry_point_allowed(ep):
                continue
            dist = ep.dist.name if ep.dist is not None else "?"
            version = ep.dist.version if ep.dist is not None else "?"
            if ep.name in self.loaded:
                other = self.loaded[ep.name]
                if other.distribution == dist:
                    continue  # the same distribution seen twice on sys.path
                raise PluginError(
                    f"plugin name {ep.name!r} is registered by two distributions: "
                    f"{other.distribution} {other.version} and {dist} {version}"
                )
            info = LoadedPlugin(ep.name, dist, version, ep.value)
            try:
                obj = ep.load()
            except Exception as exc:  # noqa: BLE001 - any import failure is the plugin's fault
                raise PluginError(f"plugin {info.label} failed to import {ep.value!r}: "
                                  f"{type(exc).__name__}: {exc}") from exc
            self.register(obj, info)

    def register(self, obj: Any, info: LoadedPlugin) -> None:
        """Register one plugin object, turning pluggy's validation errors into one line."""
        try:
            self.pm.register(obj, name=info.name)
        except pluggy.PluginValidationError as exc:
            raise PluginError(f"plugin {info.label}: {_one_line_validation(exc)}") from exc
        self.loaded[info.name] = info

    def check(self) -> None:
        """Refuse hookimpls without a spec, then index every stage implementation."""
        for hook_name, impls in self._unknown_hooks():
            known = [n for n in dir(self.pm.hook)
                     if n.startswith("momallm_") and getattr(self.pm.hook, n).spec is not None]
            close = difflib.get_close_matches(hook_name, known, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            for plugin_name in impls:
                raise PluginError(
                    f"plugin {self.loaded[plugin_name].label}: hook {hook_name!r} has no "
                    f"specification in momallm_pipeline.hookspecs{hint}"
                )
        self._index_stages()

    def _unknown_hooks(self):
        out = []
        for name in dir(self.pm.hook):
            if not name.startswith("momallm_"):
                continue
            caller = getattr(self.pm.hook, name)
            if caller.spec is None:
                out.append((name, [self.pm.get_name(i.plugin) for i in caller.get_hookimpls()]))
        return out

    def _index_stages(self) -> None:
        for group, hook_name in STAGE_HOOKS.items():
            caller = getattr(self.pm.hook, hook_name)
            for hookimpl in caller.get_hookimpls():
                plugin_name = self.pm.get_name(hookimpl.plugin)
                info = self.loaded.get(plugin_name) or LoadedPlugin(plugin_name, "?", "?", "?")
                entries = hookimpl.function()
                if entries is None:
                    continue
                if isinstance(entries, StageImpl):
                    entries = [entries]
                for entry in entries:
                    if not isinstance(entry, StageImpl):
                        raise PluginError(
                            f"plugin {info.label}: {hook_name} must return StageImpl entries, "
                            f"got {type(entry).__name__}"
                        )
                    taken = self.implementations[group].get(entry.name)
                    if taken is not None:
                        raise PluginError(
                            f"{group} implementation {entry.name!r} is claimed by two plugins: "
                            f"{taken.label} and {info.label}; block one with {BLOCK_ENV}"
                        )
                    self.implementations[group][entry.name] = RegisteredImpl(entry, info)

    # -- lookup ----------------------------------------------------------------------
    def implementation(self, group: str, name: str) -> RegisteredImpl:
        impls = self.implementations.get(group)
        if impls is None:
            raise PluginError(f"unknown stage {group!r}; stages are: {', '.join(STAGE_HOOKS)}")
        if name not in impls:
            valid = ", ".join(sorted(impls)) or "none installed"
            raise PluginError(f"{group} implementation {name!r} does not exist; valid names: {valid}")
        return impls[name]

    def distinfo(self) -> list[dict[str, str]]:
        return [p.as_dict() for p in sorted(self.loaded.values(), key=lambda p: p.name)]


def _one_line_validation(exc: pluggy.PluginValidationError) -> str:
    text = " ".join(str(exc).split())
    if "hookimpl definition" in text and "can not be found in the hookspec" in text:
        hook = text.split("for hook", 1)[1].split()[0].strip("'\"") if "for hook" in text else "?"
        args = text.split("Argument(s)", 1)[1].split("are declared")[0].strip()
        return f"hook {hook!r} takes argument(s) {args} that its specification does not have"
    return text


_HOST: PluginHost | None = None


def get_host(refresh: bool = False) -> PluginHost:
    """The process-wide plugin host, loaded and checked on first use."""
    global _HOST
    if _HOST is None or refresh:
        host = PluginHost()
        host.load_entry_points()
        host.check()
        _HOST = host
    return _HOST
