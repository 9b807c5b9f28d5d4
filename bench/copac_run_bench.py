"""Wall time of a whole 25-episode CopAC run (Pendulum-v1, lesion 0.5, d = 2, N = 10 evaluation
episodes after each online episode, Q calibration on), with each stimulation search, and the
ratio to the authors' Python implementation's time quoted in issue 5 (1886 s on this kind of
machine; it needs torch, so it is not run here).

    .venv/bin/python bench/copac_run_bench.py [--searches gradient grid cem] [--seed 0]
"""

from __future__ import annotations

import argparse
import tempfile

from copac_cpp.experiments import run

QUOTED_PEER_S = 1886.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--searches", nargs="+", default=["gradient", "grid", "cem"])
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print(f"{'search':>9} {'wall s':>8} {'x peer':>7} {'eval ep 25':>11}")
    for search in args.searches:
        with tempfile.TemporaryDirectory() as out:
            s = run.run(
                run.parse_args(
                    [
                        *"--task Pendulum-v1 --method copac --lesion 0.5 --stim-dim 2 --episodes 25".split(),
                        *"--eval-episodes 10 --seed".split(),
                        str(args.seed),
                        "--search",
                        search,
                        "--out",
                        out,
                    ]
                )
            )
        print(f"{search:>9} {s['wall_s']:8.1f} {QUOTED_PEER_S / s['wall_s']:7.1f} {s['eval_returns'][-1]:11.1f}")


if __name__ == "__main__":
    main()
