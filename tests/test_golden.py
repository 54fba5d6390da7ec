"""Small inputs give layers equal to the committed goldens under `fatigue-usd diff`."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from conftest import fatigue_usd

sys.path.insert(0, str(Path(__file__).resolve().parent / "golden"))
import make  # noqa: E402

GOLDEN = Path(__file__).resolve().parent / "golden"


@pytest.fixture(scope="module")
def golden_shot(tmp_path_factory) -> Path:
    return make.author(tmp_path_factory.mktemp("golden"))


@pytest.mark.parametrize("name", make.GOLDEN_LAYERS)
def test_layer_matches_its_golden(golden_shot, name):
    golden = GOLDEN / (Path(name).stem + ".usda")
    result = fatigue_usd("diff", str(golden), str(golden_shot / name), "--tolerance", "1e-4", check=False)
    assert result.returncode == 0, f"{name} differs from its golden (run tests/golden/make.py --update and review):\n{result.stdout}"


def test_diff_reports_a_real_difference(golden_shot, tmp_path):
    """The golden check could fail: a changed sample is caught, and exit code is 1."""
    from pxr import Sdf

    changed = tmp_path / "state.usda"
    layer = Sdf.Layer.OpenAsAnonymous(str(golden_shot / "state.usda"))
    path = Sdf.Path("/Character.fatigue:heartRate")
    layer.SetTimeSample(path, 3.0, layer.QueryTimeSample(path, 3.0) + 1.0)
    changed.write_text(layer.ExportToString())
    result = fatigue_usd("diff", str(GOLDEN / "state.usda"), str(changed), "--tolerance", "1e-4", check=False)
    assert result.returncode == 1
    assert "fatigue:heartRate" in result.stdout and "time 3" in result.stdout
