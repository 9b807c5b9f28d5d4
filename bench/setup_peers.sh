#!/usr/bin/env bash
# The peer environment for bench/sac_vs_sb3.py: Stable-Baselines3 and torch (CPU) in
# bench/.venv-peers, never in the project's own environment.
set -euo pipefail
cd "$(dirname "$0")"
PYTHON=${PYTHON:-python3}
[ -x .venv-peers/bin/python ] || "$PYTHON" -m venv .venv-peers
.venv-peers/bin/python -m pip install -q --upgrade pip
.venv-peers/bin/python -m pip install -q stable-baselines3 "gymnasium==0.29.1" "numpy<2"
