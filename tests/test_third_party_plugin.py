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
from conftest import REPO, run_sigframe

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


def readme_plugin_example() -> str:
    """The Python block of the README's "Writing a plugin" section: what a user would copy."""
    text = (REPO / "README.md").read_text(encoding="utf-8")
    section = text[text.index("## Writing a plugin") :]
    return section.split("```python\n", 1)[1].split("```", 1)[0]


@pytest.fixture(scope="module")
def plugin_site(tmp_path_factory):
    root = tmp_path_factory.mktemp("tiny")
    src = root / "src"
    src.mkdir()
    (src / "pyproject.toml").write_text(PLUGIN_PYPROJECT)
    (src / "tiny_recognizer.py").write_text(readme_plugin_example())
    (src / "tiny_broken.py").write_text("import a_module_that_does_not_exist\n")
    site = root / "site"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--quiet",
            "--no-deps",
            "--no-build-isolation",
            "--no-index",
            "--target",
            str(site),
            str(src),
        ],
        check=True,
        capture_output=True,
        text=True,
        timeout=300,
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
    reading = names[("recognizer", "tiny-reading")]
    assert reading["plugin"] == "sigframe-tiny-recognizer:tiny"
    assert [p["name"] for p in reading["params"]] == ["h", "gamma_recall", "casefold"]
    # the broken entry point is reported by name and takes nothing else down
    assert ("route", "tsp") in names and ("venue", "image") in names
    (failure,) = doc["load_failures"]
    assert failure["plugin"] == "sigframe-tiny-recognizer:broken"
    assert "a_module_that_does_not_exist" in failure["error"]


def test_plugin_selected_from_yaml(plugin_site, tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(
        textwrap.dedent("""\
        recognizer:
          name: tiny-reading
          params: {gamma_recall: 0.5, h: 2}
        run: {seed: 1}
    """)
    )
    proc = run_sigframe("validate", cfg, "--print", env=env_with(plugin_site))
    assert proc.returncode == 0, proc.stderr
    assert "name: tiny-reading" in proc.stdout and "gamma_recall: 0.5" in proc.stdout
    bad = run_sigframe("validate", cfg, "--set", "recognizer.params.h=-1", env=env_with(plugin_site))
    assert bad.returncode == 2
    assert "recognizer.params.h: Input should be greater than or equal to 0" in bad.stderr


def test_without_the_package_the_name_is_unknown(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("recognizer: {name: tiny-reading}\n")
    proc = run_sigframe("validate", cfg)
    assert proc.returncode == 2
    assert (
        "unknown recognizer 'tiny-reading'; registered recognizers: chinese-clip, clip, ocr-edit, retrieval"
        in proc.stderr
    )


def test_the_readme_example_recognizes_and_observes(plugin_site):
    """The README's plugin is a working recognizer, and its episode hook is one the episodes call."""
    script = textwrap.dedent("""\
        import json
        from sigframe import default_registry
        from sigframe.episode import _episode_hooks
        from sigframe.signage import TextEvidence
        import numpy as np
        rec = default_registry().build("recognizer", "tiny-reading", gamma_recall=0.6)
        rec.prepare(["Thomas Cook", "Ayako Sushi", "Tanguy"], None, None)
        ev = TextEvidence(np.zeros(4), None, (("AYAKO SUSHl", 0.8), ("open", 0.3)))
        ranked = rec.rank(ev)
        best = rec.recognise(ev, {"Thomas Cook", "Tanguy"})
        class Ep:  # what the hook reads of an episode
            class agent:
                class goals:
                    goals_log = [1, 2, 3]
        extra = _episode_hooks([]).sigframe_episode_metrics(episode=Ep, metrics={})
        print(json.dumps({"top": ranked[0].name, "score": ranked[0].score, "restricted": best and best.name,
                          "extra": extra}))
    """)
    proc = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, env=env_with(plugin_site), timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["top"] == "Ayako Sushi" and out["score"] > 0.9
    assert out["restricted"] is None  # outside the candidates nothing clears gamma_recall
    assert {"goals_planned": 3} in out["extra"]
