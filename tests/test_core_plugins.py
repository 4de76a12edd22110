"""Plugin loading and validation: every failure is one clear line naming the plugin."""

from __future__ import annotations

from importlib.metadata import EntryPoint

import pytest

from momallm_pipeline.config import StageConfig
from momallm_pipeline.hookspecs import StageImpl, hookimpl
from momallm_pipeline.plugins import LoadedPlugin, PluginError, PluginHost, get_host


class MisspelledHook:
    @hookimpl
    def momallm_planerz(self):
        return []


class BrokenSignature:
    @hookimpl
    def momallm_llm_call(self, tag, bogus_argument):
        pass


class PlannerDup:
    @hookimpl
    def momallm_planners(self):
        return [StageImpl(name="dup", factory=lambda c, x: None, schema=StageConfig)]


class NotAStageImpl:
    @hookimpl
    def momallm_planners(self):
        return ["greedy"]


def info(name, dist="thirdparty-dist", version="1.2"):
    return LoadedPlugin(name, dist, version, f"{name}_module")


def test_hookimpl_without_spec_names_plugin_and_distribution():
    host = PluginHost()
    host.register(MisspelledHook(), info("oops"))
    with pytest.raises(PluginError) as err:
        host.check()
    message = str(err.value)
    assert "'oops' (distribution thirdparty-dist 1.2)" in message
    assert "momallm_planerz" in message and "did you mean 'momallm_planners'" in message
    assert "\n" not in message


def test_hookimpl_with_wrong_signature_is_refused_at_registration():
    host = PluginHost()
    with pytest.raises(PluginError) as err:
        host.register(BrokenSignature(), info("badsig"))
    message = str(err.value)
    assert "'badsig' (distribution thirdparty-dist 1.2)" in message
    assert "momallm_llm_call" in message and "bogus_argument" in message
    assert "\n" not in message


def test_two_plugins_claiming_one_stage_name():
    host = PluginHost()
    host.register(PlannerDup(), info("first", "dist-a"))
    host.register(PlannerDup(), info("second", "dist-b"))
    with pytest.raises(PluginError) as err:
        host.check()
    message = str(err.value)
    assert "planner implementation 'dup' is claimed by two plugins" in message
    assert "dist-a" in message and "dist-b" in message


def test_stage_hook_must_return_stage_impls():
    host = PluginHost()
    host.register(NotAStageImpl(), info("strings"))
    with pytest.raises(PluginError, match="'strings'.*must return StageImpl entries, got str"):
        host.check()


def test_unknown_implementation_lists_valid_names():
    host = PluginHost()
    host.register(PlannerDup(), info("first"))
    host.check()
    with pytest.raises(PluginError, match=r"planner implementation 'nope' does not exist; valid names: dup"):
        host.implementation("planner", "nope")


def fake_entry_point(name):
    return EntryPoint(name=name, value="fakeworld:LineWorldPlugin", group="momallm_pipeline")


def test_blocking_and_disabling_autoload(monkeypatch):
    monkeypatch.setenv("MOMALLM_BLOCK_PLUGINS", "line")
    host = PluginHost()
    host.load_entry_points([fake_entry_point("line")])
    assert "line" not in host.loaded and host.blocked == ["line"]

    monkeypatch.delenv("MOMALLM_BLOCK_PLUGINS")
    monkeypatch.setenv("MOMALLM_DISABLE_PLUGIN_AUTOLOAD", "1")
    host = PluginHost()
    host.load_entry_points([fake_entry_point("line")])
    assert "line" not in host.loaded  # third-party, autoload off

    monkeypatch.setenv("MOMALLM_PLUGINS", "line")
    host = PluginHost()
    host.load_entry_points([fake_entry_point("line")])
    assert "line" in host.loaded  # named explicitly


def test_plugin_that_fails_to_import_is_named():
    host = PluginHost()
    broken = EntryPoint(name="broken", value="no_such_module_xyz", group="momallm_pipeline")
    with pytest.raises(PluginError, match="plugin 'broken' .* failed to import 'no_such_module_xyz'"):
        host.load_entry_points([broken])


BUILTIN = {
    "simulator": "pybullet", "mapper": "voxel_bev", "graph_builder": "voronoi",
    "room_segmenter": "door_density", "room_classifier": "embedding", "prompt_encoder": "structured",
    "planner": "greedy", "skills": "default", "llm": "local",
}


def test_builtin_stages_load_through_the_entry_point_group():
    host = get_host(refresh=True)
    for group, name in BUILTIN.items():
        impl = host.implementation(group, name)
        assert impl.plugin.distribution == "momallm-pipeline", (group, name)
        assert impl.plugin.name in host.loaded
        assert impl.plugin.module.startswith("momallm_pipeline_plugins."), impl.plugin.module


def test_blocking_a_builtin_plugin_removes_its_stage(monkeypatch):
    host = get_host(refresh=True)
    blocked = host.implementation("planner", "random").plugin.name
    monkeypatch.setenv("MOMALLM_BLOCK_PLUGINS", blocked)
    host = get_host(refresh=True)
    with pytest.raises(PluginError, match="planner implementation 'random' does not exist; valid names: .*greedy"):
        host.implementation("planner", "random")
    monkeypatch.delenv("MOMALLM_BLOCK_PLUGINS")
    get_host(refresh=True)
