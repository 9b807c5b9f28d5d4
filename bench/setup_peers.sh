#!/usr/bin/env bash
# The peer environment for bench/sac_vs_sb3.py and bench/sb3_peer.py: Stable-Baselines3 and
# torch (CPU) in bench/.venv-peers, never in the project's own environment.
#
# bench/sb3_peer.py runs SB3 and copac in one process, so copac_cpp goes into the peer
# environment too, with its Gymnasium entry point (SB3's SubprocVecEnv workers find copac/*
# ids only through it). COPAC_PEER_INSTALL=link (the default when this checkout's
# python/copac_cpp holds a built extension, see docs/usage.md) links the checkout in as an
# editable install would, without building it a second time; COPAC_PEER_INSTALL=pip builds and
# installs the package with pip; COPAC_PEER_INSTALL=none skips copac_cpp (sac_vs_sb3.py needs none).
set -euo pipefail
cd "$(dirname "$0")"
PYTHON=${PYTHON:-python3}
[ -x .venv-peers/bin/python ] || "$PYTHON" -m venv .venv-peers
.venv-peers/bin/python -m pip install -q --upgrade pip
# moviepy: Gymnasium 0.29.1's RecordVideo writes its mp4 files with it; pygame: the renderer of the
# classic-control tasks (Pendulum), as in the project's own dependencies
.venv-peers/bin/python -m pip install -q stable-baselines3 "gymnasium==0.29.1" "numpy<2" "moviepy<2" "pygame>=2.1"

if compgen -G "../python/copac_cpp/_core*.so" > /dev/null; then default=link; else default=pip; fi
case "${COPAC_PEER_INSTALL:-$default}" in
  link)
    .venv-peers/bin/python - "$(cd .. && pwd)" <<'PY'
import sys, sysconfig, tomllib
from pathlib import Path

repo = Path(sys.argv[1])
project = tomllib.loads((repo / "pyproject.toml").read_text())["project"]
site = Path(sysconfig.get_paths()["purelib"])
(site / "copac_cpp_checkout.pth").write_text(f"{repo / 'python'}\n")
info = site / f"copac_cpp-{project['version']}.dist-info"
info.mkdir(exist_ok=True)
(info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: copac_cpp\nVersion: {project['version']}\n")
lines = []
for group, entries in project.get("entry-points", {}).items():
    lines.append(f"[{group}]")
    lines += [f"{name} = {value}" for name, value in entries.items()]
(info / "entry_points.txt").write_text("\n".join(lines) + "\n")
print(f"copac_cpp linked from {repo / 'python'} with its entry points")
PY
    ;;
  pip) .venv-peers/bin/python -m pip install -q .. ;;
  none) ;;
  *) echo "COPAC_PEER_INSTALL should be link, pip or none" >&2; exit 2 ;;
esac
