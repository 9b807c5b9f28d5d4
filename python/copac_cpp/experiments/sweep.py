"""A lesion sweep: every (task, method, lesion, seed) run, each in its own directory, resumable.

    python -m copac_cpp.experiments.sweep --tasks Pendulum-v1 Reacher-v4 --methods copac copac-random \\
        --lesions 0 0.25 0.5 0.75 1 --seeds 0 1 2 --out runs/sweep [--workers 2] [--backend local|ray] \\
        [--perturb-levels gravity=0.6 none gravity=1.4] \\
        [--ray-address ADDR] [--oracle] [any option of a run: --episodes 25 --eval-episodes 10 ...]

Every option of a single run (run.py's parser) passes through to each run. A run's directory is
DIR/runs/<task>/<method>/lesion<p>/seed<s>[-<hash of its other non-default options>], with a
perturbed world's level (``--perturb-levels gravity=0.6 none gravity=1.4``) between lesion and seed
(see sweep_plan); a run whose directory holds summary.json and the same request.json is finished and
skipped, so a killed sweep continues where it stopped: a run that was under way resumes from its last
checkpoint (run.py --resume in DIR/.resume/<its path>, kept while its request is the same). A job
runs outside its final directory, which appears by one rename, so a partial run is never taken for a
finished one.
``--oracle`` adds each distinct injury's (and world's) oracle bound (copac_cpp.experiments.oracle) in
DIR/oracle/. ``--workers N`` runs N jobs at a time on a process pool, ``--backend ray`` as Ray
tasks on a local Ray (N CPUs) or the cluster at ``--ray-address`` (whose nodes need copac_cpp).
DIR/sweep.json records each invocation's command and commit; DIR/failures.json the jobs that
raised (they are retried by the next invocation).
"""

from __future__ import annotations

import argparse
import contextlib
import fcntl
import importlib.util
import json
import os
import shutil
import sys
import time
import uuid
from pathlib import Path

import yaml

from copac_cpp.experiments import provenance, run
from copac_cpp.experiments.run_dir import progress_bar
from copac_cpp.experiments.run_options import copy_actions, pass_through_actions, to_argv
from copac_cpp.experiments.sweep_backends import BACKENDS, run_jobs
from copac_cpp.experiments.sweep_job import REQUEST_FILE
from copac_cpp.experiments.sweep_plan import KIND_MODULES, Job, plan

MODULE = "copac_cpp.experiments.sweep"
SCRATCH = ".partial"  # jobs' scratch and staged directories; cleared when a sweep starts
RESUMABLE = ".resume"  # run jobs' checkpointed directories: kept until installed, so a killed sweep resumes them
REPLACED = ".replaced"  # finished directories whose request no longer matches, moved aside


def build_parser() -> argparse.ArgumentParser:
    # allow_abbrev=False: --seed (a run's option) must not be read as an abbreviation of --seeds
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    p.add_argument("--tasks", nargs="+", required=True, help="task ids")
    p.add_argument("--methods", nargs="+", choices=run.METHODS, default=list(run.METHODS), help="default: every method")
    p.add_argument("--lesions", nargs="+", type=float, default=[0.0, 0.25, 0.5, 0.75, 1.0])
    p.add_argument(
        "--perturb-levels",
        nargs="+",
        default=None,
        metavar="LEVEL",
        help="a grid axis of worlds: each level one value of a run's --perturb (gravity=1.4; "
        "gravity=1.4,obs_scale=0.8 for several; none or 1 for the nominal world); perturbed runs "
        "get a directory level, lesion<p>/gravity1.4/seed<s> (default: no axis, every run in "
        "--perturb's world)",
    )
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2], help="each run's --seed")
    p.add_argument("--out", required=True, help="the sweep's directory")
    p.add_argument("--workers", type=int, default=1, help="jobs at a time (1: in this process)")
    p.add_argument("--backend", choices=BACKENDS, default="local")
    p.add_argument("--ray-address", default=None, help="an existing Ray cluster (default: start a local Ray)")
    p.add_argument("--oracle", action="store_true", help="also run each distinct injury's oracle bound")
    p.add_argument(
        "--skip-invalid",
        action="store_true",
        help="leave out the grid points a run rejects (run.check_args: a method a task cannot run, "
        "say) instead of refusing the sweep",
    )
    copy_actions(pass_through_actions(run.build_parser()), p.add_argument_group("each run's options (run.py)"))
    return p


def complete(config) -> dict:
    """`config` (a dict or Namespace by dest) with every option left out set to its default."""
    values = dict(vars(config) if isinstance(config, argparse.Namespace) else config)
    parser = build_parser()
    known = {a.dest: a for a in parser._actions if a.dest != "help"}
    unknown = set(values) - set(known)
    if unknown:
        raise ValueError(f"unknown sweep options {sorted(unknown)}; known: {sorted(known)}")
    for dest, action in known.items():
        if dest not in values:
            if action.required:
                raise ValueError(f"the sweep needs {action.option_strings[0]} ({dest!r})")
            values[dest] = action.default
    if values["workers"] < 1:
        raise ValueError(f"--workers should be >= 1, got {values['workers']}")
    return values


def equivalent_command(config: dict) -> str:
    actions = [a for a in build_parser()._actions if a.dest != "help"]
    return provenance.command(MODULE, to_argv(actions, config))


def is_finished(root: Path, job: Job) -> bool:
    d = root / job.path
    try:
        return (d / "summary.json").is_file() and json.loads((d / "request.json").read_text()) == job.request
    except (OSError, ValueError):
        return False


def prepare_resumable(root: Path, jobs: list[Job]) -> None:
    """Keeps each run job's resumable directory only if it was started for the same request."""
    for job in jobs:
        d = root / RESUMABLE / job.path
        if job.kind != "run":
            continue
        try:
            same = json.loads((d / REQUEST_FILE).read_text()) == job.request
        except (OSError, ValueError):
            same = False
        if not same:
            shutil.rmtree(d, ignore_errors=True)
            d.mkdir(parents=True, exist_ok=True)
            (d / REQUEST_FILE).write_text(json.dumps(job.request, indent=2) + "\n")


def install(root: Path, job: Job, result: dict, origin: dict) -> None:
    """Writes a finished job's files beside the sweep's directories, then renames them into place."""
    if "summary.json" not in result["files"]:
        raise RuntimeError(f"{job.path}: the job finished without writing summary.json")
    final = root / job.path
    staged = root / SCRATCH / f"staged-{uuid.uuid4().hex}"
    for name, data in result["files"].items():
        (staged / name).parent.mkdir(parents=True, exist_ok=True)
        (staged / name).write_bytes(data)
    config = staged / "config.yaml"
    if config.exists():  # the job ran in scratch: say where its directory is
        values = yaml.safe_load(config.read_text())
        if isinstance(values, dict) and "out" in values:
            values["out"] = str(final)
            config.write_text(yaml.safe_dump(values, sort_keys=False))
    (staged / "log.txt").write_text(result["log"])
    origin = dict(origin, job_wall_s=result["wall_s"], job_cpu_s=result["cpu_s"])
    (staged / "provenance.json").write_text(json.dumps(origin, indent=2) + "\n")
    (staged / "request.json").write_text(json.dumps(job.request, indent=2) + "\n")
    if final.exists():
        aside = root / REPLACED / f"{job.path.replace('/', '+')}-{time.strftime('%Y%m%d-%H%M%S')}"
        aside.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(str(final), str(aside))
    final.parent.mkdir(parents=True, exist_ok=True)
    os.rename(staged, final)
    shutil.rmtree(root / RESUMABLE / job.path, ignore_errors=True)


@contextlib.contextmanager
def exclusive(root: Path):
    """One sweep at a time per directory (the lock goes with the process, even on SIGKILL)."""
    with open(root / ".lock", "w") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise RuntimeError(f"another sweep is writing {root}") from None
        yield


def record_invocation(root: Path, command: str, config: dict) -> None:
    path = root / "sweep.json"
    history = json.loads(path.read_text()) if path.exists() else []
    history.append(
        dict(
            command=command, commit=provenance.code_version(), started=time.strftime("%Y-%m-%dT%H:%M:%S"), config=config
        )
    )
    path.write_text(json.dumps(history, indent=2) + "\n")


def run_sweep(config, command: str | None = None, quiet: bool = False) -> dict:
    """Runs what the sweep `config` (dict or Namespace, by dest; see build_parser) asks for and has
    not finished. Returns counts: jobs, finished_before, ran, failed (list), invalid (list)."""
    config = complete(config)
    command = command or equivalent_command(config)
    jobs, invalid = plan(config)
    if invalid and not config["skip_invalid"]:
        reasons = "\n".join(f"  {' '.join(argv)}: {reason}" for argv, reason in invalid)
        raise ValueError(f"{len(invalid)} runs of the grid are invalid (--skip-invalid leaves them out):\n{reasons}")
    if config["oracle"] and importlib.util.find_spec(KIND_MODULES["oracle"]) is None:
        raise ValueError(f"--oracle needs {KIND_MODULES['oracle']}, which this copac_cpp does not have")
    root = Path(config["out"])
    root.mkdir(parents=True, exist_ok=True)
    say = (lambda *a, **k: None) if quiet else print
    with exclusive(root):
        shutil.rmtree(root / SCRATCH, ignore_errors=True)
        record_invocation(root, command, config)
        todo = [job for job in jobs if not is_finished(root, job)]
        prepare_resumable(root, todo)
        say(
            f"sweep {root}: {len(jobs)} jobs, {len(jobs) - len(todo)} finished, {len(todo)} to run"
            + (f" ({len(invalid)} invalid grid points left out)" if invalid else ""),
            flush=True,
        )
        origin = dict(commit=provenance.code_version(), command=command)
        failures = []
        with progress_bar(len(todo), "sweep", unit="job") as bar:
            for k, (job, result) in enumerate(
                run_jobs(
                    todo,
                    config["backend"],
                    config["workers"],
                    config["ray_address"],
                    str(root / SCRATCH),
                    str(root / RESUMABLE),
                ),
                1,
            ):
                if result["ok"]:
                    try:
                        install(root, job, result, origin)
                    except RuntimeError as e:
                        result = dict(result, ok=False, error=str(e))
                if not result["ok"]:
                    failures.append(
                        dict(
                            path=job.path,
                            kind=job.kind,
                            argv=list(job.argv),
                            error=result["error"],
                            log=result["log"][-4000:],
                        )
                    )
                    bar.write(f"FAILED {job.path}: {result['error'].strip().splitlines()[-1]}")
                elif bar.disable and not quiet:
                    print(f"[{k}/{len(todo)}] {job.path} ({result['wall_s']:.1f} s)", flush=True)
                bar.update(1)
        (root / "failures.json").write_text(json.dumps(failures, indent=2) + "\n")
        shutil.rmtree(root / SCRATCH, ignore_errors=True)
    say(f"sweep {root}: {len(todo) - len(failures)} ran, {len(failures)} failed", flush=True)
    return dict(
        jobs=len(jobs),
        finished_before=len(jobs) - len(todo),
        ran=len(todo) - len(failures),
        failed=failures,
        invalid=invalid,
    )


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    args = build_parser().parse_args(argv)
    result = run_sweep(args, command=provenance.command(MODULE, argv))
    if result["failed"]:
        sys.exit(1)


if __name__ == "__main__":
    main()
