"""Our SAC against Stable-Baselines3's SAC (torch on CPU, one thread), same machine, same run.

Times `learn` on Pendulum-v1 for both at (64-64, batch 100) and (256-256, batch 256), as
whole-training wall time divided by environment steps (collection and the one gradient step
per env step included), and prints the ratios. SB3 and torch are never project
dependencies: they live in the peer environment that `bench/setup_peers.sh` creates, and this
script runs them there in a subprocess.

    .venv/bin/python bench/sac_vs_sb3.py [--peer-python bench/.venv-peers/bin/python]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

import copac_cpp

CONFIGS = [((64, 64), 100, 5000), ((256, 256), 256, 1500)]  # hidden, batch, env steps
PEER_SNIPPET = r"""
import json, sys, time, warnings
warnings.simplefilter("ignore")
import torch
torch.set_num_threads(1)
from stable_baselines3 import SAC
hidden, batch, steps, seed = json.loads(sys.argv[1])
model = SAC("MlpPolicy", "Pendulum-v1", batch_size=batch, seed=seed, device="cpu",
            policy_kwargs=dict(net_arch=list(hidden)), verbose=0)
start = time.perf_counter()
model.learn(total_timesteps=steps)
print(json.dumps({"wall": time.perf_counter() - start, "torch": torch.__version__}))
"""


def ours(hidden, batch, steps, seed) -> float:
    settings = copac_cpp.SacSettings(hidden=list(hidden), batch_size=batch, seed=seed, buffer_size=steps)
    trainer = copac_cpp.SacTrainer("Pendulum-v1", "", settings)
    start = time.perf_counter()
    trainer.run(steps)
    return time.perf_counter() - start


def peer(python, hidden, batch, steps, seed) -> tuple[float, str]:
    out = subprocess.run(
        [python, "-c", PEER_SNIPPET, json.dumps([hidden, batch, steps, seed])],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    result = json.loads(out.strip().splitlines()[-1])
    return result["wall"], result["torch"]


def main() -> None:
    default_peer = Path(__file__).resolve().parent / ".venv-peers" / "bin" / "python"
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--peer-python", default=str(default_peer))
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    if not Path(args.peer_python).exists():
        sys.exit(f"no peer environment at {args.peer_python}; run bench/setup_peers.sh first")
    print(f"{'hidden':>9s} {'batch':>5s} {'steps':>6s} {'SB3 ms/step':>12s} {'copac ms/step':>14s} {'ratio':>7s}")
    for hidden, batch, steps in CONFIGS:
        sb3, mine = [], []
        for r in range(args.repeats):  # interleaved, so drifts in machine speed hit both
            wall, torch_version = peer(args.peer_python, hidden, batch, steps, r)
            sb3.append(wall / steps * 1e3)
            mine.append(ours(hidden, batch, steps, r) / steps * 1e3)
        s, m = statistics.median(sb3), statistics.median(mine)
        print(f"{'-'.join(map(str, hidden)):>9s} {batch:5d} {steps:6d} {s:12.3f} {m:14.3f} {s / m:6.1f}x")
    print(f"(medians of {args.repeats}; SB3 on torch {torch_version}, 1 thread)")


if __name__ == "__main__":
    main()
