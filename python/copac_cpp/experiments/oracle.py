"""The oracle bound of an injury: how much of the deficit a greedy coprocessor could recover
with a perfect brain model.

    python -m copac_cpp.experiments.oracle --task Pendulum-v1 --lesion 0.5 --stim-dim 2 \
        --eval-episodes 10 --seed 2 --out runs/oracle/pendulum-seed2

Same options as ``copac_cpp.experiments.run`` (``--method`` and the learner's options are
ignored). The bound stimulates with argmax_c min(Q1, Q2)(s, f(s, c)), f the true injured brain
in place of f-hat (the reference's 100-per-dimension grid up to d = 2, above that a gradient
search that matches the grid on the true brain), on the same N evaluation episodes a run uses.
A run at this line has no brain-model deficit left; an injury whose bound stays near the
injured line cannot be helped much through these stimulation channels by a greedy coprocessor.
``--planning`` adds the planning bound: model-predictive control by the cross-entropy method
over stimulation sequences of ``--planning-horizon`` steps, with the true brain and a copy of
the simulator in the world's exact state at every decision (C++ tasks; about 40 s for ten
Pendulum episodes, far longer on the 1000-step tasks). Writes
``DIR/config.yaml`` and ``DIR/summary.json`` (``oracle_return`` and its std and returns, next to
``healthy_return`` and ``injured_return``, ``oracle_recovered_fraction``, and
``planning_return``, null without ``--planning``).
"""

from __future__ import annotations

import time

from copac_cpp import _core, assets
from copac_cpp.experiments import config as config_layer
from copac_cpp.experiments import run as run_module
from copac_cpp.experiments.run_dir import RunDir
from copac_cpp.tasks import PYTHON_TASK_IDS


def build_parser():
    """run's options (those of the learner are ignored) and the planning bound's."""
    p = run_module.build_parser()
    p.description = __doc__.splitlines()[0]
    p.add_argument("--planning", action="store_true", help="also the planning bound (C++ tasks)")
    p.add_argument("--planning-horizon", type=int, default=40, help="stimulation steps planned ahead")
    p.add_argument("--planning-population", type=int, default=64, help="sequences per CEM iteration")
    p.add_argument("--planning-iterations", type=int, default=4, help="CEM iterations per decision")
    return p


OracleConfig = config_layer.config_class(build_parser(), "OracleConfig", __name__)


def parse_args(argv=None) -> OracleConfig:
    return config_layer.parse(build_parser(), OracleConfig, argv)


def oracle_policy(mdp, q1, q2, amplitude: float):
    """The greedy oracle of the brain behind an M-bar (C++ or Python task)."""
    if isinstance(mdp, _core.CoprocessorMdp):
        return _core.greedy_oracle(mdp, q1, q2, amplitude)
    return _core.greedy_oracle_of_brain(mdp.stimulated_brain, q1, q2, amplitude)


def run(args) -> dict:
    """Computes the bound and writes DIR/summary.json; returns the summary."""
    run_module.check_args(args, method_rules=False)
    if getattr(args, "planning", False) and args.task in PYTHON_TASK_IDS:
        raise ValueError(f"the planning bound copies the simulator's state; {args.task} is stepped from Python")
    brain = run_module.default_brain(args)
    q1, q2 = run_module.world_critics(args)
    envelope = _core.EnvelopeSettings()
    placement = run_module.electrode_placement(args, brain, envelope)
    mdp = run_module.coprocessor_mdp(args, brain, args.lesion, envelope, placement)
    evaluate = run_module.evaluator(args.task)
    n, first = args.eval_episodes, run_module.eval_seed(args.seed)
    healthy, injured = run_module.reference_lines(args, brain, envelope, evaluate, placement)
    run_dir = RunDir(args.out, dict(vars(args), brain=brain, eval_first_seed=first), ["episode", "return"])
    start = time.perf_counter()
    mean, std, returns = evaluate(mdp, oracle_policy(mdp, q1, q2, envelope.amplitude), n, first)
    for i, r in enumerate(returns):
        run_dir.log(dict(episode=i, **{"return": r}))
    planning = None
    if getattr(args, "planning", False):
        planner = _core.PlanningOraclePolicy(
            mdp,
            str(assets.model_root()),
            horizon=args.planning_horizon,
            population=args.planning_population,
            iterations=args.planning_iterations,
            seed=args.seed,
            amplitude=envelope.amplitude,
        )
        planning = evaluate(mdp, planner, n, first)[0]
    deficit = healthy - injured
    patient_seeds = {k: v for k, v in run_module.seeds(args).items() if k != "learner_seed"}
    summary = dict(
        task=args.task,
        lesion=args.lesion,
        stim_dim=args.stim_dim,
        seed=args.seed,
        **patient_seeds,
        brain=brain,
        electrodes=args.electrodes,
        perturbation=run_module.perturbation(args),
        eval_episodes=n,
        eval_first_seed=first,
        healthy_return=healthy,
        injured_return=injured,
        oracle_return=mean,
        oracle_std=std,
        oracle_returns=list(returns),
        oracle_recovered_fraction=(mean - injured) / deficit if deficit != 0 else None,
        planning_return=planning,
        wall_s=time.perf_counter() - start,
    )
    run_dir.finish(summary)
    return summary


def main(argv=None) -> None:
    try:
        s = run(parse_args(argv))
    except (ValueError, FileNotFoundError) as e:  # bad input: the message, not a traceback
        raise SystemExit(f"oracle: error: {e}") from None
    print(
        f"oracle bound on {s['task']} (lesion {s['lesion']}, d = {s['stim_dim']}, seed {s['seed']}): "
        f"healthy {s['healthy_return']:.1f}, injured {s['injured_return']:.1f}, "
        f"bound {s['oracle_return']:.1f} (recovers {s['oracle_recovered_fraction']:.2f})"
        + (f", planning bound {s['planning_return']:.1f}" if s["planning_return"] is not None else "")
        + f" in {s['wall_s']:.1f} s"
    )


if __name__ == "__main__":
    main()
