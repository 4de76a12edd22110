"""Command-line entry points: ``momallm`` (the Hydra app) and ``momallm-plugins``."""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from .errors import UserError
from .plugins import PluginError, get_host

CONFIG_MODULE = "momallm_pipeline_conf"
log = logging.getLogger("momallm_pipeline")


def _fail(message: str) -> "SystemExit":
    first = message.strip().splitlines()[0] if message.strip() else "unknown error"
    print(f"momallm: error: {first}", file=sys.stderr)
    return SystemExit(2)


def _load_host():
    from .config import store_schemas

    host = get_host()
    store_schemas(host)
    return host


def main() -> None:
    """``momallm [overrides...]``: compose the config and run the episodes."""
    import hydra
    from hydra.core.hydra_config import HydraConfig
    from omegaconf.errors import OmegaConfBaseException

    try:
        host = _load_host()
    except PluginError as exc:
        raise _fail(str(exc)) from None
    _register_help_resolver()

    @hydra.main(version_base="1.3", config_path=f"pkg://{CONFIG_MODULE}", config_name="config")
    def _run(cfg) -> float:
        from .runner import run

        run_dir = Path(HydraConfig.get().runtime.output_dir)
        try:
            summary = run(cfg, run_dir, host)
        except (PluginError, UserError, OmegaConfBaseException) as exc:
            raise _fail(str(exc)) from None
        except KeyboardInterrupt:
            raise SystemExit(130) from None
        log.info("results in %s: success_rate %.1f, spl %.1f, auc_e %.1f over %d episodes",
                 run_dir, summary["success_rate"], summary["spl"], summary["auc_e"], summary["episodes"])
        return float(summary["success_rate"])

    _run()


def _options_of(loader) -> dict[str, list[str]]:
    """Every option of every config group that the loader's search path (plugins included)
    sees, without the ``<impl>_schema`` entries that only type the YAML files."""
    return {g: [o for o in loader.get_group_options(g) if not o.endswith("_schema")]
            for g in sorted(loader.list_groups("")) if g != "hydra"}


def _group_options() -> dict[str, list[str]]:
    from hydra import initialize_config_module
    from hydra.core.global_hydra import GlobalHydra

    with initialize_config_module(config_module=CONFIG_MODULE, version_base="1.3"):
        return _options_of(GlobalHydra.instance().config_loader())


def _help_group_options() -> str:
    """``${momallm_group_options:}`` in ``hydra.help.template``: the groups for ``--help``."""
    from hydra.core.global_hydra import GlobalHydra

    options = _options_of(GlobalHydra.instance().config_loader())
    return "\n".join(f"{group}: {', '.join(names)}" for group, names in options.items())


def _register_help_resolver() -> None:
    from omegaconf import OmegaConf

    if not OmegaConf.has_resolver("momallm_group_options"):
        OmegaConf.register_new_resolver("momallm_group_options", _help_group_options)


def plugins_main(argv: list[str] | None = None) -> None:
    """``momallm-plugins``: list stage implementations and config group options."""
    parser = argparse.ArgumentParser(prog="momallm-plugins", description=plugins_main.__doc__)
    parser.parse_args(argv)
    try:
        host = _load_host()
    except PluginError as exc:
        raise _fail(str(exc)) from None
    rows = [(group, name, r.plugin.name, r.plugin.distribution, r.plugin.version,
             r.entry.description + (" [oracle]" if r.entry.oracle else ""))
            for group, impls in host.implementations.items() for name, r in sorted(impls.items())]
    providers = {r[2] for r in rows}
    for plugin in sorted(host.loaded.values(), key=lambda p: p.name):
        if plugin.name not in providers:  # lifecycle-only plugins: loggers, figures, recorders
            hooks = sorted(h.name for h in host.pm.get_hookcallers(host.pm.get_plugin(plugin.name)) or [])
            rows.append(("observer", "-", plugin.name, plugin.distribution, plugin.version,
                         "listens to " + ", ".join(hooks)))
    options = sorted(_group_options().items())
    if not sys.stdout.isatty():  # plain lines for scripts and pipes; rich would truncate cells
        for row in rows:
            print("\t".join(row))
        for group, names in options:
            print(f"{group}=\t{', '.join(names)}")
    else:
        from rich.console import Console
        from rich.table import Table

        console = Console()
        table = Table(title="Stage implementations")
        for column in ("stage", "name", "plugin", "distribution", "version", "description"):
            table.add_column(column)
        for row in rows:
            table.add_row(*row)
        console.print(table)
        group_table = Table(title="Config group options (select with GROUP=OPTION)")
        group_table.add_column("group")
        group_table.add_column("options")
        for group, names in options:
            group_table.add_row(group, ", ".join(names))
        console.print(group_table)
    if host.blocked:
        print(f"blocked plugins: {', '.join(host.blocked)}")
