"""Value clips and farm chunks compose to exactly what a single-layer run writes."""

from __future__ import annotations

import numpy as np
import pytest
from pxr import Usd, UsdGeom

from conftest import ROOT, fatigue_usd

BASE = ROOT / "scenes" / "character.usda"
ANIMATED = [
    ("/Character/Body", "points"),
    ("/Character/Body", "primvars:fatigue:flush"),
    ("/Character/Body", "primvars:fatigue:sweat"),
    ("/Character/FatigueAnatomy/LungLeft", "points"),
    ("/Character/FatigueAnatomy/Heart", "points"),
    ("/Character/FatigueSweatDroplets", "points"),
    ("/Character/FatigueSweatDroplets", "widths"),
    # Face weights: a clip set on the SkelAnimation beside the motion layer's.
    ("/Character/FatigueAnimation", "blendShapeWeights"),
    # State: clips on the root prim, above every prim listed before.
    *[("/Character", f"fatigue:{name}") for name in (
        "heartRate", "respirationRate", "lungVolume", "heartVolume", "flush", "sweat",
        "activeSweatGlands", "skinTemperature", "exertion", "mouthOpen", "nostrilFlare")],
]


def author(capture, out, *extra):
    fatigue_usd("author", "--capture", str(capture), "--base", str(BASE), "--out", str(out), "--fps", "3", "--quiet", *extra)


def composed(out):
    return Usd.Stage.Open(str(out / "shot.usda"))


def assert_same_values(a: Usd.Stage, b: Usd.Stage):
    end = int(a.GetEndTimeCode())
    assert end == int(b.GetEndTimeCode()) and end > 40
    # Every frame, and times between frames (interpolation across chunk boundaries).
    times = [float(t) for t in range(end + 1)] + [t + 0.5 for t in range(end)]
    for prim, name in ANIMATED:
        attr_a = a.GetPrimAtPath(prim).GetAttribute(name)
        attr_b = b.GetPrimAtPath(prim).GetAttribute(name)
        assert attr_a and attr_b, (prim, name)
        for t in times:
            va, vb = attr_a.Get(t), attr_b.Get(t)
            assert va is not None and vb is not None, (prim, name, t)
            # Between samples USD interpolates in clip time vs stage time: the same
            # arithmetic in another order, so allow one float32 ulp there; samples are exact.
            if t == int(t) and name != "primvars:fatigue:flush" and name != "primvars:fatigue:sweat":
                np.testing.assert_array_equal(np.asarray(va), np.asarray(vb), err_msg=f"{prim}.{name} at {t}")
            else:
                np.testing.assert_allclose(np.asarray(va), np.asarray(vb), rtol=1e-6, atol=1e-9, err_msg=f"{prim}.{name} at {t}")


@pytest.fixture(scope="module")
def single(synth_capture, tmp_path_factory):
    out = tmp_path_factory.mktemp("single") / "shot"
    author(synth_capture, out, "--chunk-frames", "0")
    return out


def test_clipped_equals_single_layer(synth_capture, single, tmp_path):
    out = tmp_path / "clipped"
    author(synth_capture, out, "--chunk-frames", "10")
    for layer in ("chest", "state", "face"):
        assert (out / "clips" / f"{layer}.0000.usdc").exists() and (out / "clips" / f"{layer}.manifest.usda").exists()
    assert_same_values(composed(single), composed(out))
    assert "passed" in fatigue_usd("validate", str(out / "shot.usda")).stdout


def test_farm_chunks_then_assemble_equal_single_layer(synth_capture, single, tmp_path):
    out = tmp_path / "farm"
    frames = int(composed(single).GetEndTimeCode()) + 1
    # Out of order, as a scheduler might run them.
    starts = list(range(0, frames, 20))[::-1]
    for start in starts:
        author(synth_capture, out, "--chunk-frames", "20", "--frames", f"{start}:{min(start + 20, frames)}")
    assert not (out / "shot.usda").exists(), "chunk runs write only chunks"
    author(synth_capture, out, "--chunk-frames", "20", "--assemble")
    assert_same_values(composed(single), composed(out))


def test_farm_assembles_with_blend_shape_chest(synth_capture, tmp_path):
    """--chest blendshapes writes the chest layer whole, so --assemble wants no chest chunks."""
    single, out = tmp_path / "single", tmp_path / "farm"
    author(synth_capture, single, "--chest", "blendshapes", "--chunk-frames", "0")
    frames = int(composed(single).GetEndTimeCode()) + 1
    for start in range(0, frames, 40):
        author(synth_capture, out, "--chest", "blendshapes", "--chunk-frames", "40", "--frames", f"{start}:{min(start + 40, frames)}")
    author(synth_capture, out, "--chest", "blendshapes", "--chunk-frames", "40", "--assemble")
    assert not list((out / "clips").glob("chest.*"))
    stage_a, stage_b = composed(single), composed(out)
    weights_a = stage_a.GetPrimAtPath("/Character/FatigueAnimation").GetAttribute("blendShapeWeights")
    weights_b = stage_b.GetPrimAtPath("/Character/FatigueAnimation").GetAttribute("blendShapeWeights")
    for t in range(frames):
        np.testing.assert_array_equal(np.asarray(weights_a.Get(t)), np.asarray(weights_b.Get(t)), err_msg=f"at {t}")


def test_assemble_with_a_missing_chunk_is_a_clear_error(synth_capture, tmp_path):
    out = tmp_path / "partial"
    author(synth_capture, out, "--chunk-frames", "20", "--frames", "0:20")
    r = fatigue_usd("author", "--capture", str(synth_capture), "--base", str(BASE), "--out", str(out), "--fps", "3", "--chunk-frames", "20", "--assemble", "--quiet", check=False)
    assert r.returncode == 2
    assert "missing" in r.stderr and "--frames 20:40" in r.stderr


def test_misaligned_frames_are_refused(synth_capture, tmp_path):
    r = fatigue_usd("author", "--capture", str(synth_capture), "--base", str(BASE), "--out", str(tmp_path / "x"), "--fps", "3", "--chunk-frames", "20", "--frames", "5:20", "--quiet", check=False)
    assert r.returncode == 2 and "chunk boundary" in r.stderr
