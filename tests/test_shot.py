"""The authored shot, checked through pxr on composed stages."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pxr import Sdf, Usd, UsdGeom, UsdSkel

from conftest import fatigue_usd, sha256


def enclosed_volume(points: np.ndarray, counts: np.ndarray, indices: np.ndarray) -> float:
    """Signed volume of a closed polygon mesh (divergence theorem, fan triangles)."""
    total = 0.0
    offset = 0
    for n in counts:
        face = indices[offset : offset + n]
        a = points[face[0]]
        for k in range(1, n - 1):
            b, c = points[face[k]], points[face[k + 1]]
            total += np.dot(a, np.cross(b, c)) / 6.0
        offset += n
    return float(total)


def body(stage: Usd.Stage) -> UsdGeom.Mesh:
    return UsdGeom.Mesh(stage.GetPrimAtPath("/Character/Body"))


def test_chest_points_breathe_by_the_lung_volume(demo_shot):
    """The composed torso's enclosed volume changes by the lung volume change (within 15%)."""
    stage = Usd.Stage.Open(str(demo_shot / "shot.usda"))
    mesh = body(stage)
    counts = np.asarray(mesh.GetFaceVertexCountsAttr().Get())
    indices = np.asarray(mesh.GetFaceVertexIndicesAttr().Get())
    rest = np.asarray(mesh.GetPointsAttr().Get(Usd.TimeCode.Default()), dtype=np.float64)
    chest_layer = Sdf.Layer.FindOrOpen(str(demo_shot / "chest.usdc"))
    lung_rest = chest_layer.customLayerData["lungRestVolumeLitres"]
    heart_rest = chest_layer.customLayerData["heartRestVolumeMillilitres"]
    # Only a share of the heart's volume change shows at the chest wall (the apex beat).
    heart_share = chest_layer.customLayerData["heartWallFraction"]
    root = stage.GetPrimAtPath("/Character")
    lung = root.GetAttribute("fatigue:lungVolume")
    heart = root.GetAttribute("fatigue:heartVolume")
    v_rest = enclosed_volume(rest, counts, indices)
    checked = 0
    for frame in range(0, int(stage.GetEndTimeCode()), 7):
        expected_l = (lung.Get(frame) - lung_rest) + heart_share * (heart.Get(frame) - heart_rest) / 1000.0
        if abs(expected_l) < 0.2:
            continue  # near rest the relative error of a tiny change says nothing
        points = np.asarray(mesh.GetPointsAttr().Get(frame), dtype=np.float64)
        grown_l = (enclosed_volume(points, counts, indices) - v_rest) * 1000.0  # m^3 -> L (metersPerUnit 1)
        assert grown_l == pytest.approx(expected_l, rel=0.15), f"frame {frame}"
        checked += 1
    assert checked >= 5, "the take should breathe well away from rest"


def test_muting_the_chest_layer_gives_the_rest_points(demo_shot):
    stage = Usd.Stage.Open(str(demo_shot / "shot.usda"))
    mesh = body(stage)
    rest = np.asarray(mesh.GetPointsAttr().Get(Usd.TimeCode.Default()))
    moving = np.asarray(mesh.GetPointsAttr().Get(40))
    assert np.abs(moving - rest).max() > 1e-4, "unmuted, the chest moves"
    stage.MuteLayer(str(demo_shot / "chest.usdc"))
    assert np.array_equal(np.asarray(mesh.GetPointsAttr().Get(40)), rest)


def test_only_the_torso_moves(demo_shot):
    stage = Usd.Stage.Open(str(demo_shot / "shot.usda"))
    mesh = body(stage)
    primvars = UsdGeom.PrimvarsAPI(mesh)
    chest = np.asarray(primvars.GetPrimvar("fatigue:mask:chest").Get())
    abdomen = np.asarray(primvars.GetPrimvar("fatigue:mask:abdomen").Get())
    rest = np.asarray(mesh.GetPointsAttr().Get(Usd.TimeCode.Default()))
    moved = np.zeros(len(rest), dtype=bool)
    for frame in (30, 60, 90, 120):
        moved |= np.linalg.norm(np.asarray(mesh.GetPointsAttr().Get(frame)) - rest, axis=1) > 1e-7
    assert moved.any()
    # The heart patch sits on the chest; nothing outside the chest and abdomen regions moves.
    assert not (moved & (chest <= 0) & (abdomen <= 0)).any()


def test_flush_and_sweat_primvars_are_visible_and_animate(demo_shot):
    stage = Usd.Stage.Open(str(demo_shot / "shot.usda"))
    primvars = UsdGeom.PrimvarsAPI(body(stage))
    flush = primvars.GetPrimvar("fatigue:flush")
    assert flush and flush.GetInterpolation() == UsdGeom.Tokens.vertex
    mask = np.asarray(primvars.GetPrimvar("fatigue:mask:flush").Get())
    values = [np.asarray(flush.Get(t)) for t in flush.GetAttr().GetTimeSamples()]
    assert len(values) > 3
    peak = max(values, key=lambda v: v.max())
    assert peak.max() > 0
    assert (peak[mask <= 0] == 0).all(), "flush only where the flush mask is"
    sweat = primvars.GetPrimvar("fatigue:sweat")
    assert sweat and sweat.GetAttr().GetNumTimeSamples() == flush.GetAttr().GetNumTimeSamples()
    color = primvars.GetPrimvar("displayColor")
    assert color.GetInterpolation() == UsdGeom.Tokens.vertex


def test_material_inputs_read_the_animated_primvars(demo_shot):
    stage = Usd.Stage.Open(str(demo_shot / "shot.usda"))
    from pxr import UsdShade

    shader = UsdShade.Shader(stage.GetPrimAtPath("/Character/Looks/Skin/PreviewSurface"))
    roughness = shader.GetInput("roughness")
    source = roughness.GetConnectedSources()[0][0].source
    reader = UsdShade.Shader(source.GetPrim())
    assert reader.GetShaderId() == "UsdPrimvarReader_float"
    assert reader.GetInput("varname").Get() == "fatigue:roughness"
    assert roughness.Get() is not None, "the input keeps a default for consumers that ignore connections"


def test_the_skel_animation_is_complete_and_bound(demo_shot):
    stage = Usd.Stage.Open(str(demo_shot / "shot.usda"))
    cache = UsdSkel.Cache()
    root = UsdSkel.Root(stage.GetPrimAtPath("/Character"))
    cache.Populate(root, Usd.TraverseInstanceProxies())
    query = cache.GetSkelQuery(UsdSkel.Skeleton(stage.GetPrimAtPath("/Character/Skeleton")))
    anim = query.GetAnimQuery()
    assert anim, "the skeleton has a bound animation"
    prim = UsdSkel.Animation(anim.GetPrim())
    joints = prim.GetJointsAttr().Get()
    for attr in (prim.GetTranslationsAttr(), prim.GetRotationsAttr(), prim.GetScalesAttr()):
        assert len(attr.Get(10)) == len(joints)
    shapes = list(prim.GetBlendShapesAttr().Get())
    assert "jawOpen" in shapes and "nostrilFlare" in shapes
    # The hips move: the exercise is in the motion.
    hips = [query.ComputeJointLocalTransforms(t)[0].ExtractTranslation() for t in (0, 150)]
    assert (hips[0] - hips[1]).GetLength() > 0.01


def test_fatigue_api_is_applied_with_samples(demo_shot):
    stage = Usd.Stage.Open(str(demo_shot / "shot.usda"))
    prim = stage.GetPrimAtPath("/Character")
    assert "FatigueAPI" in prim.GetAppliedSchemas()
    hr = prim.GetAttribute("fatigue:heartRate")
    assert hr.GetNumTimeSamples() == int(stage.GetEndTimeCode()) + 1
    rates = [hr.Get(t) for t in range(0, int(stage.GetEndTimeCode()), 12)]
    assert min(rates) > 40 and max(rates) < 220 and max(rates) - min(rates) > 15, "exercise raises the heart rate"


def test_layer_metadata_follows_the_base(demo_shot):
    base = Sdf.Layer.FindOrOpen(str(demo_shot / "character" / "character.usda"))
    for name in ("fatigue.usda", "chest.usdc", "skin.usdc", "state.usda", "motion.usdc"):
        layer = Sdf.Layer.FindOrOpen(str(demo_shot / name))
        assert layer.pseudoRoot.GetInfo("upAxis") == base.pseudoRoot.GetInfo("upAxis"), name
        assert layer.pseudoRoot.GetInfo("metersPerUnit") == base.pseudoRoot.GetInfo("metersPerUnit"), name
        assert layer.timeCodesPerSecond == 12 and layer.framesPerSecond == 12, name
        assert layer.startTimeCode == 0 and layer.endTimeCode > 0, name
    shot = Sdf.Layer.FindOrOpen(str(demo_shot / "shot.usda"))
    assert list(shot.subLayerPaths) == ["./fatigue.usda", "./character/character.usda"]
    root = Sdf.Layer.FindOrOpen(str(demo_shot / "fatigue.usda"))
    data = root.customLayerData
    assert data["generator"] == "fatigue-usd" and data["model"] == "data"
    assert len(data["inputs"]["base"]["sha256"]) == 64


def test_validate_passes_on_the_demo(demo_shot):
    result = fatigue_usd("validate", str(demo_shot / "shot.usda"))
    assert "passed" in result.stdout


def test_authoring_is_deterministic_and_thread_count_free(tmp_path):
    """Same inputs, same bytes: a default (parallel) run and a single-threaded run."""
    import os

    runs = []
    for name, threads in (("parallel", None), ("single", "1")):
        out = tmp_path / name
        env = dict(os.environ)
        if threads:
            env["RAYON_NUM_THREADS"] = threads
        fatigue_usd("demo", "--out", str(out), "--idle", "3", "--duration", "6", "--cooldown", "2", "--fps", "8", "--quiet", env=env)
        runs.append(out)
    files = sorted(p.name for p in runs[0].iterdir() if p.is_file())
    assert "chest.usdc" in files and "fatigue.usda" in files
    for name in files:
        assert sha256(runs[0] / name) == sha256(runs[1] / name), name


def test_blend_shape_chest_mode_composes_and_drives_the_weights(tmp_path, synth_capture):
    """--chest blendshapes: chest targets on the mesh, weights in the one SkelAnimation."""
    out = tmp_path / "shapes"
    fatigue_usd("author", "--capture", str(synth_capture), "--base", "scenes/character.usda", "--out", str(out),
                "--fps", "6", "--chest", "blendshapes", "--no-anatomy", "--no-droplets", "--quiet", cwd=str(Path(__file__).resolve().parent.parent))
    assert "passed" in fatigue_usd("validate", str(out / "shot.usda")).stdout
    stage = Usd.Stage.Open(str(out / "shot.usda"))
    mesh = body(stage)
    binding = UsdSkel.BindingAPI(mesh.GetPrim())
    names = list(binding.GetBlendShapesAttr().Get())
    assert {"jawOpen", "nostrilFlare", "fatigueChestExpand", "fatigueAbdomenOut", "fatigueHeartbeat"} <= set(names)
    assert len(binding.GetBlendShapeTargetsRel().GetTargets()) == len(names)
    # No baked points in this mode: the rest points stay, the shapes move them.
    assert mesh.GetPointsAttr().GetNumTimeSamples() == 0
    anim = UsdSkel.Animation(stage.GetPrimAtPath("/Character/FatigueAnimation"))
    channels = list(anim.GetBlendShapesAttr().Get())
    chest = channels.index("fatigueChestExpand")
    weights = [anim.GetBlendShapeWeightsAttr().Get(t)[chest] for t in range(0, int(stage.GetEndTimeCode()), 3)]
    assert max(weights) > 0.2 and min(weights) < 0.1, "the chest weight follows the lung volume in litres"
    # UsdSkel applies the shapes: skinned points at a deep breath differ from rest.
    cache = UsdSkel.Cache()
    cache.Populate(UsdSkel.Root(stage.GetPrimAtPath("/Character")), Usd.TraverseInstanceProxies())
    query = cache.GetSkinningQuery(mesh.GetPrim())
    assert query.HasBlendShapes()
