"""Locate and install the third-party model files that the MuJoCo tasks load.

Nothing third-party is committed to this repository. The files come from pinned packages:
Gymnasium's MJCF from the installed ``gymnasium`` package, MyoSuite's ``myo_sim`` models from
the ``myosuite`` wheel on PyPI (downloaded with pip, unpacked, never imported). The layout
under the model root is the one the C++ registry expects::

    <root>/gymnasium/<name>.xml
    <root>/myosuite/envs/myo/assets/...     (task XMLs, which include ../../../../simhive/...)
    <root>/myosuite/simhive/myo_sim/...     (bodies, muscles, meshes)

Run ``python -m copac_cpp.assets`` once to install everything (the setup script does).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

MYOSUITE_VERSION = "2.1.5"
GYMNASIUM_MODELS = ("inverted_double_pendulum.xml", "reacher.xml", "swimmer.xml")
_MYOSUITE_MEMBERS = ("myosuite/envs/myo/assets/", "myosuite/simhive/myo_sim/")
_MYOSUITE_STAMP = ".complete-myosuite-" + MYOSUITE_VERSION


def model_root() -> Path:
    """``$COPAC_MODEL_ROOT`` if set, else ``~/.cache/copac/models`` (as the C++ side)."""
    env = os.environ.get("COPAC_MODEL_ROOT")
    return Path(env) if env else Path.home() / ".cache" / "copac" / "models"


def install_gymnasium_models(root: Path | None = None) -> Path:
    """Copies Gymnasium's MuJoCo MJCF files into ``root/gymnasium`` (cheap, idempotent)."""
    import gymnasium

    root = root or model_root()
    source = Path(gymnasium.__file__).parent / "envs" / "mujoco" / "assets"
    target = root / "gymnasium"
    target.mkdir(parents=True, exist_ok=True)
    for name in GYMNASIUM_MODELS:
        if not (target / name).exists():
            shutil.copyfile(source / name, target / name)
    return target


def myosuite_installed(root: Path | None = None) -> bool:
    return ((root or model_root()) / "myosuite" / _MYOSUITE_STAMP).exists()


def install_myosuite_models(root: Path | None = None, wheel: Path | None = None) -> Path:
    """Unpacks MyoSuite's model files from its pinned wheel into ``root/myosuite``.

    ``wheel`` is a local ``MyoSuite-2.1.5-py3-none-any.whl``; without it pip downloads it.
    """
    root = root or model_root()
    target = root / "myosuite"
    if myosuite_installed(root):
        return target
    with tempfile.TemporaryDirectory() as tmp:
        if wheel is None:
            subprocess.run(
                [sys.executable, *"-m pip download --no-deps --quiet -d".split(), tmp, f"myosuite=={MYOSUITE_VERSION}"],
                check=True,
            )
            wheel = next(Path(tmp).glob("*.whl"))
        with zipfile.ZipFile(wheel) as archive:
            for member in archive.namelist():
                if not member.startswith(_MYOSUITE_MEMBERS) or member.endswith("/"):
                    continue
                relative = Path(member).relative_to("myosuite")
                if ".." in relative.parts:
                    raise RuntimeError(f"refusing wheel member outside the tree: {member}")
                out = target / relative
                out.parent.mkdir(parents=True, exist_ok=True)
                with archive.open(member) as src, open(out, "wb") as dst:
                    shutil.copyfileobj(src, dst)
    (target / _MYOSUITE_STAMP).touch()
    return target


def main() -> None:
    root = model_root()
    print("gymnasium models:", install_gymnasium_models(root))
    print("myosuite models: ", install_myosuite_models(root))


if __name__ == "__main__":
    main()
