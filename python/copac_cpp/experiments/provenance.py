"""Which code made a result: the commit (or package version) and the command."""

from __future__ import annotations

import shlex
import subprocess
import sys
from functools import lru_cache
from pathlib import Path

import copac_cpp

PACKAGE_DIR = Path(copac_cpp.__file__).resolve().parent


def _git(*args: str) -> str:
    return subprocess.run(
        ["git", *args], cwd=PACKAGE_DIR, capture_output=True, text=True, check=True, timeout=10
    ).stdout.strip()


@lru_cache(maxsize=1)
def code_version() -> str:
    """`git rev-parse --short HEAD` of the checkout this package runs from ("+dirty" when tracked
    files differ from it), else "copac_cpp <version>" (an installed wheel has no checkout; a venv
    inside a checkout does not count: the package must be that checkout's python/copac_cpp)."""
    try:
        top = Path(_git("rev-parse", "--show-toplevel")).resolve()
        if top / "python" / "copac_cpp" != PACKAGE_DIR:
            raise RuntimeError("the package is not this checkout's")
        commit = _git("rev-parse", "--short", "HEAD")
        dirty = subprocess.run(["git", "diff", "--quiet", "HEAD", "--", "."], cwd=top, timeout=10).returncode != 0
        return commit + ("+dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError, RuntimeError):
        from importlib.metadata import PackageNotFoundError, version

        try:
            return f"copac_cpp {version('copac_cpp')}"
        except PackageNotFoundError:
            return "copac_cpp (unknown version)"


def command(module: str, argv: list[str] | None = None) -> str:
    """The shell command `python -m module argv...` (argv: this process's arguments by default)."""
    argv = sys.argv[1:] if argv is None else argv
    return shlex.join(["python", "-m", module, *map(str, argv)])
