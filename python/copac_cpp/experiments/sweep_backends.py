"""Where a sweep's jobs run: in this process, on a local process pool, or as Ray tasks.

Every backend calls sweep_job.execute and yields (job, result) as jobs finish, in any order; the
results are the same whichever backend ran them (the runs are deterministic under their seeds).
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Iterator

from copac_cpp.experiments.sweep_job import execute
from copac_cpp.experiments.sweep_plan import Job

BACKENDS = ("local", "ray")


def run_jobs(
    jobs: list[Job],
    backend: str = "local",
    workers: int = 1,
    ray_address: str | None = None,
    scratch: str | None = None,
    resume_root: str | None = None,
) -> Iterator[tuple[Job, dict]]:
    """scratch: the jobs' temporary folder on this machine (see sweep_job.execute); resume_root: where
    each run job keeps its checkpointed directory (resume_root/<job path>) so that a killed sweep's
    runs resume. Neither is used on a Ray cluster given by address, whose nodes may not see them."""
    if backend == "ray" and ray_address:
        scratch = resume_root = None
    calls = [(job.kind, list(job.argv), scratch, resume_dir(resume_root, job)) for job in jobs]
    if backend == "local":
        return _in_this_process(jobs, calls) if workers <= 1 else _on_a_pool(jobs, calls, workers)
    if backend == "ray":
        return _on_ray(jobs, calls, workers, ray_address)
    raise ValueError(f"backend should be one of {', '.join(BACKENDS)}, got {backend!r}")


def resume_dir(resume_root: str | None, job: Job) -> str | None:
    """A run job's resumable directory under resume_root (oracle jobs start afresh)."""
    return None if resume_root is None or job.kind != "run" else os.path.join(resume_root, job.path)


def _in_this_process(jobs: list[Job], calls):
    for job, call in zip(jobs, calls):
        yield job, execute(*call)


def _exit_with_parent() -> None:
    """A pool worker's initializer: a worker whose sweep was killed (SIGKILL leaves no chance to shut
    the pool down) would otherwise wait for work forever."""
    parent = os.getppid()

    def watch():
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _pool_context():
    """forkserver where the platform has it, else spawn: never fork a process that has loaded the
    extension and may hold its threads."""
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")


def _on_a_pool(jobs: list[Job], calls, workers: int):
    with ProcessPoolExecutor(max_workers=workers, mp_context=_pool_context(), initializer=_exit_with_parent) as pool:
        pending = {pool.submit(execute, *call): job for job, call in zip(jobs, calls)}
        try:
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    yield pending.pop(future), future.result()
        finally:  # interrupted: drop what has not started
            for future in pending:
                future.cancel()


def _on_ray(jobs: list[Job], calls, workers: int, address: str | None):
    try:
        import ray
    except ImportError as e:
        raise ImportError("--backend ray needs Ray: pip install 'copac_cpp[ray]'") from e
    started_here = not ray.is_initialized()
    if started_here:
        if address:
            ray.init(address=address, logging_level="warning")
        else:
            ray.init(num_cpus=max(1, workers), include_dashboard=False, logging_level="warning")
    pending = {}
    try:
        task = ray.remote(num_cpus=1)(execute)
        pending = {task.remote(*call): job for job, call in zip(jobs, calls)}
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                yield pending.pop(ref), ray.get(ref)
    finally:
        for ref in pending:  # interrupted: drop what has not finished
            ray.cancel(ref)
        if started_here:
            ray.shutdown()
