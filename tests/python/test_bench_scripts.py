"""The Python benchmarks still run against the current bindings, at tiny sizes (no timing is
asserted: bench/ prints the ratios). bench/model_mdp_python_vs_cpp.py once broke unnoticed when the
agent's observe() began taking the whole transition."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "bench"


@pytest.mark.parametrize(
    "script, args, expect",
    [
        ("model_mdp_python_vs_cpp.py", ["--episodes", "1", "--repeats", "1", "--steps", "200"], "per M-hat step"),
        ("task_step_vs_gymnasium.py", ["--steps", "200", "--repeats", "1"], "Reacher-v4"),
    ],
)
def test_bench_script_runs(script, args, expect):
    done = subprocess.run(
        [sys.executable, str(BENCH / script), *args], capture_output=True, text=True, timeout=300, check=False
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert expect in done.stdout
