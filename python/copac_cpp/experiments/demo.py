"""The README's main job: CopAC on an injured Pendulum brain, next to its random-collection ablation.

    python -m copac_cpp.experiments.demo [--seed 0] [--episodes 25] [--out runs/demo]

Pendulum-v1, the packaged healthy MLP brain with half of its layer-2 weights lesioned, two
stimulation channels. Both methods run 25 online episodes (evaluated over 10 episodes after
each); the demo prints the evaluation returns per episode with the healthy and injured lines,
and saves them as DIR/evaluation.png. It also records DIR/copac/replay.mp4 (GIF without ffmpeg;
``--no-video`` skips it): one evaluation episode of CopAC's final policy next to the healthy and
the injured brain, with the returns and the stimulation (see copac_cpp.experiments.video).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from copac_cpp import _core
from copac_cpp.experiments import run, video

METHODS = ("copac", "copac-random")


def plot(summaries: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    first = next(iter(summaries.values()))
    for method, s in summaries.items():
        ax.plot(range(len(s["eval_returns"])), s["eval_returns"], marker="o", markersize=3, label=method)
    ax.axhline(first["healthy_return"], color="black", linestyle="--", label="healthy brain")
    ax.axhline(first["injured_return"], color="gray", linestyle=":", label="injured, no stimulation")
    ax.set_xlabel("online episode")
    ax.set_ylabel(f"evaluation return (mean of {first['eval_episodes']})")
    ax.set_title(f"{first['task']}, lesion {first['lesion']}, d = {first['stim_dim']}, seed {first['seed']}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--episodes", type=int, default=25)
    parser.add_argument("--out", default="runs/demo")
    parser.add_argument("--no-video", action="store_true", help="do not record DIR/copac/replay.mp4")
    args = parser.parse_args(argv)
    out = Path(args.out)
    summaries, replay = {}, {}
    for method in METHODS:
        run_config = run.RunConfig(
            task="Pendulum-v1",
            method=method,
            lesion=0.5,
            stim_dim=2,
            episodes=args.episodes,
            eval_episodes=10,
            seed=args.seed,
            out=str(out / method),
            resume=True,
        )  # a rerun returns (or continues) the finished runs

        def record(policy, placement, brain, envelope, run_config=run_config):
            # the live policy of the last evaluation: no re-run needed
            try:
                replay.update(
                    video.record(run_config, policy, placement, brain, envelope, Path(run_config.out) / "replay")
                )
            except _core.RenderUnavailable as e:
                replay["error"] = str(e)

        hook = record if method == "copac" and not args.no_video else None
        summaries[method] = run.run(run_config, on_last_evaluation=hook)
    first = summaries[METHODS[0]]
    print(f"Pendulum-v1, lesion 0.5, d = 2, seed {args.seed}: evaluation return (mean of 10 episodes)")
    print(f"{'episode':>7} " + " ".join(f"{m:>13}" for m in METHODS) + f" {'healthy':>9} {'injured':>9}")
    for e in range(args.episodes + 1):
        row = " ".join(f"{summaries[m]['eval_returns'][e]:13.1f}" for m in METHODS)
        print(f"{e:7d} {row} {first['healthy_return']:9.1f} {first['injured_return']:9.1f}")
    for m in METHODS:
        s = summaries[m]
        mean_train = sum(s["train_returns"]) / len(s["train_returns"])
        print(
            f"{m}: recovered fraction {s['recovered_fraction'][-1]:.2f} at episode {args.episodes}, "
            f"mean training return {mean_train:.1f}, {s['wall_s']:.1f} s"
        )
    plot(summaries, out / "evaluation.png")
    print(f"plot: {out / 'evaluation.png'}")
    if "video" in replay:
        r = replay["returns"]
        print(
            f"video: {out / 'copac' / replay['video']} (episode seed {replay['episode_seed']}: "
            f"healthy {r['healthy']:.1f}, "
            f"injured {r['injured']:.1f}, CopAC {r['stimulated']:.1f})"
        )
    elif "error" in replay:
        print(f"video: not recorded ({replay['error']})")


if __name__ == "__main__":
    main()
