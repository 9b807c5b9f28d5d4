"""Stable-Baselines3 on copac, the way SB3 users make envs (issue 14's peer check).

Trains SB3's SAC and PPO briefly on ``copac/<id>`` envs made by ``make_vec_env`` with
``SubprocVecEnv`` workers (SB3 starts them with forkserver, so they find the ids only through
Gymnasium's plugin entry point), and on ``copac_cpp.coprocessor_env`` (M-bar: a lesioned brain
driven by stimulation), once through make_vec_env and once as ``SubprocVecEnv([lambda: env])``
with an env built beforehand (which needs the env to pickle). Prints one JSON line per run:
mean evaluation return before and after training, wall time, steps per second. Then records a
video of the trained Pendulum policy with Gymnasium's RecordVideo when copac envs render
(``render_mode="rgb_array"``); where they do not, it says so and skips the video.

SB3 and torch are never project dependencies: run this in the peer environment
(``bench/setup_peers.sh`` creates it, copac_cpp included):

    bench/.venv-peers/bin/python bench/sb3_peer.py [--quick] [--out runs/sb3_peer]
"""

from __future__ import annotations

import argparse
import functools
import importlib.metadata
import json
import sys
import time
import warnings
from pathlib import Path

import gymnasium
import numpy as np


def plugin_registered() -> bool:
    """Whether an installed distribution declares copac's gymnasium.envs entry point."""
    return any(ep.value.startswith("copac_cpp.") for ep in importlib.metadata.entry_points(group="gymnasium.envs"))


def rendering_available(env_id: str) -> tuple[bool, str]:
    try:
        env = gymnasium.make(env_id, render_mode="rgb_array")
        env.reset(seed=0)
        frame = env.render()
        env.close()
    except Exception as error:  # what SB3's make_vec_env would hit with its default render_mode
        return False, f"{type(error).__name__}: {error}"
    if not (isinstance(frame, np.ndarray) and frame.ndim == 3):
        return False, f"render() returned {type(frame).__name__}, not an RGB array"
    return True, f"frames of shape {frame.shape}"


def mean_return(model, env_fn, episodes: int, seed: int) -> float:
    from stable_baselines3.common.evaluation import evaluate_policy

    env = env_fn()
    env.reset(seed=seed)
    mean, _ = evaluate_policy(model, env, n_eval_episodes=episodes, deterministic=True)
    env.close()
    return float(mean)


def run(name: str, algo_name: str, vec_env, eval_fn, steps: int, episodes: int, seed: int, **algo_kwargs):
    import stable_baselines3

    algo = getattr(stable_baselines3, algo_name)
    model = algo("MlpPolicy", vec_env, seed=seed, device="cpu", verbose=0, **algo_kwargs)
    before = mean_return(model, eval_fn, episodes, seed + 1000)
    start = time.perf_counter()
    model.learn(total_timesteps=steps)
    wall = time.perf_counter() - start
    after = mean_return(model, eval_fn, episodes, seed + 1000)
    vec_env.close()
    print(
        json.dumps(
            {
                "run": name,
                "algo": algo_name,
                "vec_env": type(vec_env).__name__,
                "n_envs": vec_env.num_envs,
                "steps": steps,
                "return_before": round(before, 2),
                "return_after": round(after, 2),
                "wall_s": round(wall, 1),
                "steps_per_s": round(steps / wall, 1),
            }
        ),
        flush=True,
    )
    return model


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("runs/sb3_peer"))
    parser.add_argument("--quick", action="store_true", help="a tenth of the steps (a smoke run)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore", DeprecationWarning)

    import stable_baselines3
    import torch
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    import copac_cpp

    torch.set_num_threads(1)
    scale = 0.1 if args.quick else 1.0
    print(
        json.dumps(
            {
                "sb3": stable_baselines3.__version__,
                "torch": torch.__version__,
                "gymnasium": gymnasium.__version__,
                "python": sys.version.split()[0],
            }
        ),
        flush=True,
    )
    if not plugin_registered():
        print(
            "copac_cpp's gymnasium.envs entry point is not installed in this environment, so SubprocVecEnv "
            "workers cannot make copac/* ids; install copac_cpp here (bench/setup_peers.sh does)",
            file=sys.stderr,
        )
        return 2
    renders, why = rendering_available("copac/Pendulum-v1")
    print(json.dumps({"render_mode_rgb_array": renders, "detail": why}), flush=True)
    # make_vec_env passes render_mode="rgb_array" unless told otherwise
    env_kwargs = {} if renders else {"render_mode": None}

    def vec(env_id, n_envs, **kwargs):
        return make_vec_env(
            env_id, n_envs=n_envs, seed=args.seed, vec_env_cls=SubprocVecEnv, env_kwargs=kwargs or env_kwargs
        )

    pendulum_eval = functools.partial(gymnasium.make, "copac/Pendulum-v1", render_mode=None)
    reacher_eval = functools.partial(gymnasium.make, "copac/Reacher-v4", render_mode=None)
    mbar = functools.partial(copac_cpp.coprocessor_env, "Pendulum-v1", brain="mlp", lesion=0.5, stim_dim=2, seed=0)

    pendulum_sac = run(
        "copac/Pendulum-v1",
        "SAC",
        vec("copac/Pendulum-v1", 2),
        pendulum_eval,
        int(6000 * scale),
        5,
        args.seed,
        learning_starts=500,
    )
    run("copac/Reacher-v4", "PPO", vec("copac/Reacher-v4", 4), reacher_eval, int(40960 * scale), 10, args.seed)
    run(
        "coprocessor_env Pendulum-v1 mlp lesion 0.5 (make_vec_env)",
        "SAC",
        make_vec_env(mbar, n_envs=2, seed=args.seed, vec_env_cls=SubprocVecEnv),
        mbar,
        int(4000 * scale),
        5,
        args.seed,
        learning_starts=500,
    )
    built = mbar()  # built first, then shipped to the worker inside the closure: it has to pickle
    run(
        "coprocessor_env Pendulum-v1 mlp lesion 0.5 (SubprocVecEnv([lambda: env]))",
        "PPO",
        SubprocVecEnv([lambda: built]),
        mbar,
        int(8192 * scale),
        5,
        args.seed,
        n_steps=1024,
    )

    if not renders:
        print(json.dumps({"video": None, "why": "copac envs do not render here (" + why + ")"}), flush=True)
        return 0
    from gymnasium.wrappers import RecordVideo

    folder = args.out / "video"
    env = RecordVideo(
        gymnasium.make("copac/Pendulum-v1", render_mode="rgb_array"),
        str(folder),
        episode_trigger=lambda episode: episode == 0,
        name_prefix="sac-pendulum",
    )
    obs, _ = env.reset(seed=args.seed)
    done = False
    while not done:
        action, _ = pendulum_sac.predict(obs, deterministic=True)
        obs, _, terminated, truncated, _ = env.step(action)
        done = terminated or truncated
    env.close()
    print(json.dumps({"video": sorted(str(p) for p in folder.glob("*.mp4"))}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
