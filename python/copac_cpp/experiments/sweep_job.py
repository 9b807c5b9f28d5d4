"""One sweep job inside a worker (this process, a pool process or a Ray task).

The job runs in a private temporary directory (a run job, where the driver gives one, in its own
resumable directory); its files come back to the sweep's driver as bytes, and only the driver
writes the sweep's run directories. A worker therefore needs no shared filesystem
(a Ray cluster's nodes may not have one) and a killed job leaves nothing behind.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import tempfile
import time
import traceback
import warnings
from pathlib import Path

import copac_cpp  # noqa: F401  (a fresh worker process loads the extension before its first job)
from copac_cpp.experiments.sweep_plan import KIND_MODULES

REQUEST_FILE = "request.json"  # what the driver asked of a resumable directory


def execute(kind: str, argv: list[str], scratch: str | None = None, resume_dir: str | None = None) -> dict:
    """Runs `KIND_MODULES[kind]`.run on argv; returns {"ok", "files": {relative path: bytes}, "log",
    "error", "wall_s", "cpu_s"}. Whatever the job prints (warnings included) goes to "log"; cpu_s is
    the worker's CPU time over the job (its cost on a shared machine, where wall time is not).

    scratch: where the job's temporary directory goes (a folder the driver clears when it starts,
    so that a killed job's files do not pile up); default the system's temporary folder.
    resume_dir: a run job's own directory that outlives the job (run.py --resume there): a killed
    job continues from its last checkpoint next time; the driver removes it once installed."""
    start, cpu = time.perf_counter(), time.process_time()
    log = io.StringIO()
    if resume_dir is not None:
        return _execute_in(kind, argv, Path(resume_dir), ["--resume"], start, cpu, log)
    if scratch is not None:
        Path(scratch).mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="job-", dir=scratch) as tmp:
        return _execute_in(kind, argv, Path(tmp) / "out", [], start, cpu, log)


def _execute_in(kind: str, argv: list[str], out: Path, extra: list[str], start: float, cpu: float, log) -> dict:
    """The job in directory `out`; returns execute's dict with the run's files (not request.json,
    which the driver writes)."""
    try:
        module = importlib.import_module(KIND_MODULES[kind])
        args = module.parse_args([*argv, "--out", str(out), *extra])
        with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log), warnings.catch_warnings():
            warnings.simplefilter("always")  # a long-lived worker would otherwise warn only for its first job
            module.run(args)
        files = {
            p.relative_to(out).as_posix(): p.read_bytes()
            for p in sorted(out.rglob("*"))
            if p.is_file() and p.name != REQUEST_FILE
        }
        return dict(
            ok=True,
            files=files,
            log=log.getvalue(),
            error=None,
            wall_s=time.perf_counter() - start,
            cpu_s=time.process_time() - cpu,
        )
    except Exception:  # the sweep records the failure and goes on with the other jobs
        return dict(
            ok=False,
            files={},
            log=log.getvalue(),
            error=traceback.format_exc(),
            wall_s=time.perf_counter() - start,
            cpu_s=time.process_time() - cpu,
        )
