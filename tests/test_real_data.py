"""Real recordings and a real third-party asset from ../shared/data (skipped when absent)."""

from __future__ import annotations

import json

import numpy as np
from pxr import Sdf, Usd, UsdGeom, UsdSkel

from conftest import ROOT, fatigue_usd, sha256, shared


def test_blender_character_with_cmu_mocap_and_a_synthetic_capture(tmp_path, synth_capture):
    base = shared("characters/male_base/male_base.usda")
    bvh = shared("mocap/bvh/cmu_13_29_jumping_jacks_squats.bvh")
    before = sha256(base)
    out = tmp_path / "shot"
    fatigue_usd("author", "--capture", str(synth_capture), "--base", str(base), "--out", str(out), "--mocap", str(bvh), "--fps", "30", "--quiet")
    assert sha256(base) == before, "the base asset must never be written"
    assert "passed" in fatigue_usd("validate", str(out / "shot.usda")).stdout
    stage = Usd.Stage.Open(str(out / "shot.usda"))
    assert UsdGeom.GetStageUpAxis(stage) == "Z"
    mesh = UsdGeom.Mesh(stage.GetPrimAtPath("/root/metarig/mesh/Cube_001"))
    rest = np.asarray(mesh.GetPointsAttr().Get(Usd.TimeCode.Default()))
    assert len(mesh.GetPointsAttr().Get(10)) == len(rest) == 1226
    # The face shapes the tool added (male_base has none) are bound on the mesh.
    binding = UsdSkel.BindingAPI(mesh.GetPrim())
    assert {"jawOpen", "nostrilFlare"} <= set(binding.GetBlendShapesAttr().Get())
    # Skinning through UsdSkel still works on the composed stage.
    cache = UsdSkel.Cache()
    cache.Populate(UsdSkel.Root(stage.GetPrimAtPath("/root/metarig")), Usd.TraverseInstanceProxies())
    query = cache.GetSkelQuery(UsdSkel.Skeleton(stage.GetPrimAtPath("/root/metarig/metarig")))
    assert query.GetAnimQuery()
    world = query.ComputeJointWorldTransforms(UsdGeom.XformCache(30))
    assert len(world) == 56


def test_wrist_only_e4_session_on_the_procedural_character(tmp_path):
    session = shared("exercise/e4/ANAEROBIC/S01")
    out = tmp_path / "shot"
    result = fatigue_usd("author", "--capture", str(session), "--base", "scenes/character.usda", "--out", str(out), "--fps", "2", "--json", "--no-droplets", cwd=str(ROOT))
    summary = json.loads(result.stdout)
    # No EKG and no belt on a wristband: heart and breathing are estimated, and say so.
    assert "lung_volume_l" in summary["estimated"]
    assert summary["frames"] > 1000
    assert "passed" in fatigue_usd("validate", str(out / "shot.usda")).stdout
    root = Sdf.Layer.FindOrOpen(str(out / "fatigue.usda"))
    assert "lung_volume_l" in list(root.customLayerData["estimated"])


def test_features_on_mitdb_finds_the_beats():
    record = shared("ecg/mitdb/100.hea")
    result = fatigue_usd("features", str(record), "--json", "--ekg-channel", "MLII")
    features = json.loads(result.stdout)
    peaks = features["ekg"]["r_peaks_s"]
    assert 2200 < len(peaks) < 2350, len(peaks)  # 2273 annotated beats
    assert 60 < features["ekg"]["hr_bpm_median"] < 90
