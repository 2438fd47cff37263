"""provenance.json: what a trial ran on, so trials are compared only where it matches."""

from __future__ import annotations

import subprocess
from importlib import metadata
from pathlib import Path

from sigframe.harness import provenance as prov


def test_provenance_names_the_packages_the_cpu_and_the_commit(tmp_path):
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text(
        "processor\t: 0\nmodel name\t: Test CPU 9000\nflags\t\t: fpu sse4_2 avx avx2 fma\n\n"
        "processor\t: 1\nmodel name\t: Test CPU 9000\nflags\t\t: fpu sse4_2 avx avx2 fma\n",
        encoding="utf-8",
    )
    got = prov.provenance(cpuinfo)
    assert got["cpu"]["model"] == "Test CPU 9000"
    assert got["cpu"]["vector_flags"] == ["sse4_2", "avx", "avx2", "fma"]  # avx512f absent: not listed
    assert got["packages"]["numpy"] == metadata.version("numpy")
    assert set(got["packages"]) == set(prov.NUMERICAL_PACKAGES)
    repo = Path(prov.__file__).resolve().parents[2]
    if (repo / ".git").exists():
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True, text=True).stdout.strip()
        assert got["git_commit"].removesuffix("+dirty") == head


def test_no_commit_outside_a_checkout_and_none_for_a_missing_package(tmp_path):
    assert prov._git_commit(tmp_path) is None  # not a checkout (nor a folder inside one)
    assert prov._version("no-such-distribution-sigframe") is None
    assert prov._cpu(tmp_path / "absent")["vector_flags"] == []
