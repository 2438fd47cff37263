"""A third-party package adds a recognizer through the `sigframe` entry-point group.

The package is built and pip-installed into a temporary directory, as a user
would install a plugin, and the installed `sigframe` then sees it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

from conftest import run_sigframe

PLUGIN_PYPROJECT = """\
[build-system]
requires = ["setuptools"]
build-backend = "setuptools.build_meta"

[project]
name = "sigframe-tiny-recognizer"
version = "0.0.1"

[project.entry-points.sigframe]
tiny = "tiny_recognizer"
broken = "tiny_broken"

[tool.setuptools]
py-modules = ["tiny_recognizer", "tiny_broken"]
"""

PLUGIN_MODULE = '''\
"""A tiny third-party recognizer plugin."""
from typing import ClassVar

from pydantic import Field

import sigframe


class EchoRecognizer(sigframe.Component):
    """Recognizes nothing; exists to show that third parties can add a recognizer."""

    kind: ClassVar[sigframe.Kind] = sigframe.Kind.RECOGNIZER
    name: ClassVar[str] = "tiny-echo"

    class Params(sigframe.Params):
        gamma_recall: float = Field(0.3, ge=0, le=1, description="recall threshold")
        h: int = Field(1, ge=0)


@sigframe.hookimpl
def sigframe_register_components(registry):
    registry.add(EchoRecognizer)
'''


@pytest.fixture(scope="module")
def plugin_site(tmp_path_factory):
    root = tmp_path_factory.mktemp("tiny")
    src = root / "src"
    src.mkdir()
    (src / "pyproject.toml").write_text(PLUGIN_PYPROJECT)
    (src / "tiny_recognizer.py").write_text(PLUGIN_MODULE)
    (src / "tiny_broken.py").write_text("import a_module_that_does_not_exist\n")
    site = root / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
         "--no-index", "--target", str(site), str(src)],
        check=True, capture_output=True, text=True, timeout=300,
    )
    return site


def env_with(site):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(site), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


def test_installed_plugin_is_listed_and_broken_one_is_reported(plugin_site):
    proc = run_sigframe("plugins", "--json", env=env_with(plugin_site))
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    names = {(c["kind"], c["name"]): c for c in doc["components"]}
    echo = names[("recognizer", "tiny-echo")]
    assert echo["plugin"] == "sigframe-tiny-recognizer:tiny"
    assert [p["name"] for p in echo["params"]] == ["gamma_recall", "h"]
    # the broken entry point is reported by name and takes nothing else down
    assert ("route", "tsp") in names and ("venue", "image") in names
    (failure,) = doc["load_failures"]
    assert failure["plugin"] == "sigframe-tiny-recognizer:broken"
    assert "a_module_that_does_not_exist" in failure["error"]


def test_plugin_selected_from_yaml(plugin_site, tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(textwrap.dedent("""\
        recognizer:
          name: tiny-echo
          params: {gamma_recall: 0.5, h: 2}
        run: {seed: 1}
    """))
    proc = run_sigframe("validate", cfg, "--print", env=env_with(plugin_site))
    assert proc.returncode == 0, proc.stderr
    assert "name: tiny-echo" in proc.stdout and "gamma_recall: 0.5" in proc.stdout
    bad = run_sigframe("validate", cfg, "--set", "recognizer.params.h=-1", env=env_with(plugin_site))
    assert bad.returncode == 2
    assert "recognizer.params.h: Input should be greater than or equal to 0" in bad.stderr


def test_without_the_package_the_name_is_unknown(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("recognizer: {name: tiny-echo}\n")
    proc = run_sigframe("validate", cfg)
    assert proc.returncode == 2
    assert "unknown recognizer 'tiny-echo'; registered recognizers: chinese-clip, clip, ocr-edit, retrieval" in proc.stderr
