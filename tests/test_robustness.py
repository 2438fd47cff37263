"""Nothing lost, nothing stale: interrupted episodes keep their outputs, bad cache entries are rebuilt,
concurrent builders agree, config values have bounds, and --out must be a folder."""

from __future__ import annotations

import json
import logging
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest
from conftest import REPO, run_sigframe

from sigframe.cache import cached_file

# ---------------------------------------------------------------- interrupts


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupted_episode_keeps_its_outputs(tmp_path, sig, status):
    out = tmp_path / "ep"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "sigframe",
            "-v",
            "run",
            REPO / "examples" / "explore-scene1.yaml",
            "--quiet",
            "--set",
            "run.max_sim_time_s=300",
            "--out",
            out,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    started = threading.Event()
    stderr: list[str] = []

    def watch():
        for line in proc.stderr:
            stderr.append(line)
            if "episode started" in line:
                started.set()

    threading.Thread(target=watch, daemon=True).start()
    try:
        assert started.wait(240), "".join(stderr)
        time.sleep(8.0)  # some steps into the episode
        proc.send_signal(sig)
        proc.wait(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == status, "".join(stderr)
    metrics = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    assert metrics["stop_reason"] == "interrupted"
    assert 0 < metrics["sim_time_s"] < 300
    trajectory = json.loads((out / "trajectory.json").read_text(encoding="utf-8"))["trajectory"]
    assert len(trajectory) >= 2 and trajectory[-1][0] == pytest.approx(metrics["sim_time_s"], abs=0.01)
    for name in ("trajectory.png", "signage_map.json", "signage_map.png", "config.resolved.yaml", "provenance.json"):
        assert (out / name).exists(), name
    assert "ending the episode after this step" in "".join(stderr)


def test_an_interrupted_trial_runs_again_in_a_sweep(tmp_path):
    from sigframe.harness.explore import finished_metrics

    (tmp_path / "metrics.json").write_text(json.dumps({"stop_reason": "interrupted", "sim_time_s": 12.0}))
    assert finished_metrics(tmp_path) is None
    (tmp_path / "metrics.json").write_text("{truncated")
    assert finished_metrics(tmp_path) is None
    (tmp_path / "metrics.json").write_text(json.dumps({"stop_reason": "time_limit", "sim_time_s": 600.0}))
    assert finished_metrics(tmp_path)["sim_time_s"] == 600.0


# ---------------------------------------------------------------- caches


def test_cached_file_rebuilds_a_bad_entry_and_leaves_no_temporary_files(tmp_path, caplog):
    path = tmp_path / "entry.json"
    builds = []

    def build(tmp):
        builds.append(tmp)
        tmp.write_text(json.dumps({"value": 42}))

    def validate(p):
        assert json.loads(p.read_text())["value"] == 42

    assert cached_file(path, build, validate, "test") == path and len(builds) == 1
    cached_file(path, build, validate, "test")
    assert len(builds) == 1  # a valid entry is reused
    path.write_text("{garbage")
    with caplog.at_level(logging.WARNING):
        cached_file(path, build, validate, "test")
    assert len(builds) == 2 and str(path) in caplog.text and "rebuilding" in caplog.text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["entry.json"]

    def broken_build(tmp):
        tmp.write_text("not what validate wants")

    with pytest.raises(json.JSONDecodeError):
        cached_file(tmp_path / "other.json", broken_build, validate, "test")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["entry.json"]  # nothing half-built left


def _prior_pool(names):
    from sigframe import default_registry
    from sigframe.signage import PriorPool

    registry = default_registry()
    spotter, generator = registry.build("spotter", "ppocr"), registry.build("generator", "font", inverted=False)
    return PriorPool.build(names, spotter, generator)


@pytest.mark.parametrize("damage", ["truncate", "garbage", "wrong-key"])
def test_a_damaged_prior_entry_is_rebuilt(tmp_path, monkeypatch, caplog, damage):
    monkeypatch.setenv("SIGFRAME_CACHE", str(tmp_path))
    first = _prior_pool(["Thomas Cook"]).entries["Thomas Cook"]
    (entry,) = (tmp_path / "priors").glob("*.npz")
    if damage == "truncate":
        entry.write_bytes(entry.read_bytes()[: entry.stat().st_size // 2])
    elif damage == "garbage":
        entry.write_bytes(os.urandom(2000))
    else:  # a valid file of another name under this one's key
        other = _prior_pool(["Ayako Sushi"])
        (second,) = set((tmp_path / "priors").glob("*.npz")) - {entry}
        entry.write_bytes(second.read_bytes())
        assert other.entries
    with caplog.at_level(logging.WARNING):
        again = _prior_pool(["Thomas Cook"]).entries["Thomas Cook"]
    assert "prior features cache entry" in caplog.text and entry.name in caplog.text
    np.testing.assert_allclose(again.features, first.features, atol=1e-5)
    caplog.clear()
    with caplog.at_level(logging.WARNING):
        _prior_pool(["Thomas Cook"])  # the rebuilt entry is valid: no warning now
    assert "cache entry" not in caplog.text


def _tiny_detector(path):
    """A one-convolution ONNX model shaped like a detector (image in, probability map out)."""
    import onnx
    from onnx import TensorProto, helper, numpy_helper

    weight = numpy_helper.from_array(np.random.default_rng(0).normal(size=(1, 3, 3, 3)).astype(np.float32), "w")
    node = helper.make_node("Conv", ["x", "w"], ["y"], pads=[1, 1, 1, 1])
    graph = helper.make_graph(
        [node],
        "tiny",
        [helper.make_tensor_value_info("x", TensorProto.FLOAT, [1, 3, 16, 16])],
        [helper.make_tensor_value_info("y", TensorProto.FLOAT, [1, 1, 16, 16])],
        [weight],
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 13)])
    model.ir_version = 8
    onnx.save(model, str(path))
    return path


@pytest.mark.parametrize("damage", ["truncate", "garbage"])
def test_a_damaged_int8_model_is_rebuilt(tmp_path, monkeypatch, caplog, damage):
    import onnxruntime as ort

    from sigframe_plugins.spotters.int8 import quantized_detector

    monkeypatch.setenv("SIGFRAME_CACHE", str(tmp_path / "cache"))
    source = _tiny_detector(tmp_path / "tiny.onnx")
    rng = np.random.default_rng(1)
    images = [rng.integers(0, 255, (16, 16, 3), dtype=np.uint8) for _ in range(4)]

    def quantize():
        return quantized_detector(
            source, lambda: images, "test/4", lambda rgb: (rgb.transpose(2, 0, 1)[None] / 255.0).astype(np.float32)
        )

    built = quantize()
    if damage == "truncate":
        built.write_bytes(built.read_bytes()[: built.stat().st_size // 2])
    else:
        built.write_bytes(os.urandom(4096))
    with caplog.at_level(logging.WARNING):
        again = quantize()
    assert again == built and "int8 detector cache entry" in caplog.text and built.name in caplog.text
    session = ort.InferenceSession(str(again), providers=["CPUExecutionProvider"])
    assert session.run(None, {"x": np.zeros((1, 3, 16, 16), np.float32)})[0].shape == (1, 1, 16, 16)


def test_two_processes_building_the_same_prior_entry_both_succeed(tmp_path):
    gate = tmp_path / "go"
    script = textwrap.dedent(f"""\
        import os, time, pathlib
        gate = pathlib.Path({str(gate)!r})
        from sigframe import default_registry
        from sigframe.signage import PriorPool
        r = default_registry()
        spotter, generator = r.build("spotter", "ppocr"), r.build("generator", "synth", variants=8)
        while not gate.exists():
            time.sleep(0.01)
        pool = PriorPool.build(["Club Bouygues Telecom"], spotter, generator)
        print(pool.entries["Club Bouygues Telecom"].features.shape)
    """)
    env = {**os.environ, "SIGFRAME_CACHE": str(tmp_path / "cache")}
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", script], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        for _ in range(2)
    ]
    time.sleep(8.0)  # both have loaded their models and wait at the gate
    gate.touch()
    outs = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [err for _, err in outs]
    assert outs[0][0] == outs[1][0]
    entries = list((tmp_path / "cache" / "priors").iterdir())
    assert len(entries) == 1 and entries[0].suffix == ".npz"  # one entry, no temporary files left
    from sigframe.signage import read_prior_entry

    with np.load(entries[0]) as data:
        key = str(data["key"])
    assert read_prior_entry(entries[0], key, "Club Bouygues Telecom").features.shape[0] > 0


# ---------------------------------------------------------------- config bounds and --out


@pytest.mark.parametrize(
    "override, field",
    [
        ("run.step_s=50", "run.step_s: Input should be less than or equal to 2"),
        ("run.max_sim_time_s=-1", "run.max_sim_time_s: Input should be greater than 0"),
        ("control.goal_reached_m=0", "control.goal_reached_m: Input should be greater than 0"),
        ("planner.params.beta=5000", "planner.params.beta: Input should be less than or equal to 1000"),
        (
            "environment.params.robot.v_max=40",
            "environment.params.robot.v_max: Input should be less than or equal to 5",
        ),
        (
            "recognizer.params.gamma_recall=1.5",
            "recognizer.params.gamma_recall: Input should be less than or equal to 1",
        ),
        ("mapper.params.l_free=0.3", "mapper.params.l_free: Input should be less than 0"),
    ],
)
def test_a_param_out_of_bounds_fails_validation_naming_the_field(override, field):
    proc = run_sigframe("validate", REPO / "examples" / "explore-scene2.yaml", "--set", override)
    assert proc.returncode == 2 and field in proc.stderr, proc.stderr


def test_bounds_are_listed_by_sigframe_plugins():
    doc = json.loads(run_sigframe("plugins", "--json").stdout)
    run = {p["name"]: p for p in doc["sections"]["run"]}
    assert run["step_s"]["bounds"] == "> 0, <= 2"
    planner = next(c for c in doc["components"] if c["name"] == "signage-aware")
    assert {p["name"]: p["bounds"] for p in planner["params"]}["beta"] == ">= 0, <= 1000"


def test_out_must_be_a_folder(tmp_path):
    file = tmp_path / "taken"
    file.write_text("not a folder")
    proc = run_sigframe("run", REPO / "examples" / "explore-scene1.yaml", "--out", file)
    assert proc.returncode == 2 and f"--out {file}: exists and is not a folder" in proc.stderr
    assert "Traceback" not in proc.stderr
    proc = run_sigframe("run", REPO / "examples" / "explore-scene1.yaml", "--out", file / "below")
    assert proc.returncode == 2 and "is a file, not a folder" in proc.stderr
