"""The ${pkg_file:...} resolver that lets config files point at packaged data."""

from __future__ import annotations

from pathlib import Path

import pytest
from omegaconf import OmegaConf
from omegaconf.errors import InterpolationResolutionError

from momallm_pipeline.config import register_resolvers


def resolve(expr: str) -> str:
    register_resolvers()
    return OmegaConf.create({"v": expr}).v


def test_pkg_file_points_into_the_installed_package():
    path = Path(resolve("${pkg_file:momallm_pipeline_plugins,planner/data/fuzzy_queries.json}"))
    assert path.is_file() and path.name == "fuzzy_queries.json"
    assert path.parent.parent.name == "planner"


@pytest.mark.parametrize("expr, message", [
    ("${pkg_file:momallm_pipeline_plugins,planner/data/none.json}", "no such data file"),
    ("${pkg_file:no_such_package_abc,x.json}", "no installed package 'no_such_package_abc'"),
    ("${pkg_file:momallm_pipeline_plugins,../pyproject.toml}", "expected a path inside the package"),
])
def test_pkg_file_errors_name_the_expression(expr, message):
    # OmegaConf wraps the resolver's UserError; the CLI prints the first line of it.
    with pytest.raises(InterpolationResolutionError, match=message) as err:
        resolve(expr)
    assert "UserError" in str(err.value) and "${pkg_file:" in str(err.value)
