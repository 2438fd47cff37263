"""CLIP, Chinese-CLIP and diffusers plugins on tiny random models (the real code path; no real weights here)."""

from __future__ import annotations

import numpy as np
import pytest

from sigframe import default_registry
from sigframe.errors import InputError
from sigframe.signage import TextEvidence

pytest.importorskip("torch")
pytest.importorskip("transformers")

REG = default_registry()


@pytest.mark.parametrize("name, maker", [("clip", "tiny_clip"), ("chinese-clip", "tiny_chinese_clip")])
def test_clip_recognizers_run_on_local_weights(tmp_path, name, maker):
    import tiny_models

    folder = getattr(tiny_models, maker)(tmp_path / name)
    rec = REG.build("recognizer", name, model_path=str(folder))
    names = ["泰潮", "樂膳", "chimac"]
    rec.prepare(names, None, None)
    crop = np.random.default_rng(0).integers(0, 255, (40, 120, 3), dtype=np.uint8)
    ev = TextEvidence(np.zeros(120, np.float32), None, (("x", 0.5),), crop)
    ranked = rec.rank(ev)
    assert sorted(m.name for m in ranked) == sorted(names)
    assert all(-1.0 <= m.score <= 1.0 for m in ranked)
    assert [m.name for m in rec.rank(ev, {"樂膳"})] == ["樂膳"]  # the h-hop restriction
    with pytest.raises(InputError, match="needs the region's image"):
        rec.rank(TextEvidence(np.zeros(120), None, ()))


def test_clip_without_weights_is_a_clear_error(tmp_path):
    with pytest.raises(InputError, match="model_path: clip needs a local model folder"):
        REG.build("recognizer", "clip").prepare(["a"], None, None)
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="not a CLIPModel folder"):
        REG.build("recognizer", "clip", model_path=str(tmp_path / "empty")).prepare(["a"], None, None)


def test_diffusers_generator_runs_a_local_pipeline(tmp_path):
    pytest.importorskip("diffusers")
    import tiny_models

    folder = tiny_models.tiny_stable_diffusion(tmp_path / "sd")
    gen = REG.build("generator", "diffusers", model_path=str(folder), images_per_name=2, steps=2, size_px=32)
    images = gen.generate("Briketenia")
    assert len(images) == 2 and images[0].shape == (32, 32, 3) and images[0].dtype == np.uint8
    assert np.array_equal(images[0], gen.generate("Briketenia")[0])  # seeded per name
    assert len(gen.generate("泰潮")) == 2  # the Chinese prompt path
    with pytest.raises(InputError, match="model_path: diffusers needs a local pipeline folder"):
        REG.build("generator", "diffusers").generate("x")
