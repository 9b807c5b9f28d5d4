"""A run directory: config.yaml, progress.csv and summary.json, written as the run goes."""

from __future__ import annotations

import csv
import json
import os
import sys
from pathlib import Path

import yaml


class RunDir:
    """Creates ``out`` and writes the files every experiment leaves behind."""

    def __init__(self, out: str | os.PathLike, config: dict, progress_fields: list[str], resume: bool = False):
        """resume: keep the rows an earlier run of this directory wrote and append to them."""
        self.path = Path(out)
        self.path.mkdir(parents=True, exist_ok=True)
        with open(self.path / "config.yaml", "w") as f:
            yaml.safe_dump(config, f, sort_keys=False)
        progress = self.path / "progress.csv"
        append = resume and progress.exists() and progress.stat().st_size > 0
        self._csv_file = open(progress, "a" if append else "w", newline="")
        self._csv = csv.DictWriter(self._csv_file, fieldnames=progress_fields)
        if not append:
            self._csv.writeheader()

    def keep_rows_up_to(self, field: str, value: float) -> None:
        """Drops the progress rows past `value` in `field`: a resumed run repeats what came after
        its checkpoint."""
        self._csv_file.close()
        progress = self.path / "progress.csv"
        with open(progress, newline="") as f:
            rows = [r for r in csv.DictReader(f) if float(r[field]) <= value]
        self._csv_file = open(progress, "w", newline="")
        self._csv = csv.DictWriter(self._csv_file, fieldnames=self._csv.fieldnames)
        self._csv.writeheader()
        self._csv.writerows(rows)
        self._csv_file.flush()

    def log(self, row: dict) -> None:
        self._csv.writerow(row)
        self._csv_file.flush()

    def finish(self, summary: dict) -> None:
        self._csv_file.close()
        tmp = self.path / "summary.json.tmp"
        tmp.write_text(json.dumps(summary, indent=2) + "\n")
        tmp.replace(self.path / "summary.json")


def progress_bar(total: int, desc: str, unit: str = "step"):
    """A tqdm bar on a terminal, nothing otherwise."""
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, disable=not sys.stderr.isatty())
