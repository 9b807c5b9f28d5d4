"""Runs in a freshly spawned interpreter for test_gymnasium_interop.py: imports gymnasium only.

Kept apart from the test module, which imports copac_cpp: a spawned child imports the module
its target function lives in.
"""

import sys


def make_and_step(env_id, seed, queue):
    """gymnasium.make(env_id) in this process, with copac_cpp never imported by us."""
    try:
        imported_before = "copac_cpp" in sys.modules
        import gymnasium

        env = gymnasium.make(env_id)
        obs, _ = env.reset(seed=seed)
        obs, reward, terminated, truncated, info = env.step(env.action_space.low * 0.0)
        queue.put(
            dict(
                imported_before=imported_before,
                max_episode_steps=env.spec.max_episode_steps,
                reward_threshold=env.spec.reward_threshold,
                obs=obs.tolist(),
                reward=float(reward),
                info=sorted(info),
            )
        )
    except Exception as error:  # reported to the parent, which fails the test with it
        queue.put(dict(error=f"{type(error).__name__}: {error}"))
