"""Author the golden shot: a 600-vertex procedural character and a 12 s synthetic capture
at 4 fps. `python tests/golden/make.py OUT` writes the layers the golden test compares;
`python tests/golden/make.py --update` rewrites the committed goldens (review the diff!)."""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from pxr import Sdf

HERE = Path(__file__).resolve().parent
# Small layers only: the heavy ones (chest, skin, anatomy) are checked by property tests.
GOLDEN_LAYERS = ("fatigue.usda", "shot.usda", "state.usda", "face.usda", "motion.usdc")


def run(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "fatigue_usd", *args, "--quiet"], check=True)


def author(work: Path) -> Path:
    base = work / "asset" / "character.usda"
    base.parent.mkdir(parents=True, exist_ok=True)
    run("character", "--out", str(base), "--vertices", "600")
    capture = work / "capture.csv"
    run("synth", "--out", str(capture), "--idle", "4", "--duration", "6", "--cooldown", "2", "--seed", "5")
    out = work / "shot"
    run("author", "--capture", str(capture), "--base", str(base), "--out", str(out), "--fps", "4", "--no-droplets", "--no-anatomy")
    return out


def text_copy(layer_path: Path, dest: Path) -> None:
    """Goldens are text, whatever format the tool wrote, so a reviewer can read them."""
    layer = Sdf.Layer.OpenAsAnonymous(str(layer_path))
    dest.write_text(layer.ExportToString())


if __name__ == "__main__":
    if sys.argv[1:] == ["--update"]:
        with tempfile.TemporaryDirectory() as tmp:
            out = author(Path(tmp))
            for name in GOLDEN_LAYERS:
                text_copy(out / name, HERE / (Path(name).stem + ".usda"))
        print("goldens updated in", HERE)
    else:
        print(author(Path(sys.argv[1])))
