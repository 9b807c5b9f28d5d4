"""A run directory: config.yaml, progress.csv and summary.json, written as the run goes."""

from __future__ import annotations

import csv
import json
import os
import sys
from pathlib import Path

import yaml


class CsvLog:
    """A CSV file written row by row, flushed after each; resume appends to an earlier one."""

    def __init__(self, path: Path, fields: list[str], resume: bool):
        self.path, self.fields = path, fields
        append = resume and path.exists() and path.stat().st_size > 0
        self._open("a" if append else "w", header=not append)

    def _open(self, mode: str, header: bool) -> None:
        self._file = open(self.path, mode, newline="")
        self._csv = csv.DictWriter(self._file, fieldnames=self.fields)
        if header:
            self._csv.writeheader()

    def keep_rows_up_to(self, field: str, value: float) -> None:
        """Drops the rows past `value` in `field`: a resumed run repeats what came after its
        checkpoint. The kept rows go to a temporary file renamed over the old one, so a kill here
        leaves one or the other."""
        self._file.close()
        with open(self.path, newline="") as f:
            rows = [r for r in csv.DictReader(f) if float(r[field]) <= value]
        tmp = self.path.with_name(self.path.name + ".tmp")
        with open(tmp, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=self.fields)
            writer.writeheader()
            writer.writerows(rows)
        tmp.replace(self.path)
        self._open("a", header=False)

    def log(self, row: dict) -> None:
        self._csv.writerow(row)
        self._file.flush()

    def close(self) -> None:
        self._file.close()


class RunDir:
    """Creates ``out`` and writes the files every experiment leaves behind."""

    def __init__(self, out: str | os.PathLike, config: dict, progress_fields: list[str], resume: bool = False):
        """resume: keep the rows an earlier run of this directory wrote and append to them."""
        self.path = Path(out)
        self.path.mkdir(parents=True, exist_ok=True)
        self.resume = resume
        write_atomically(self.path / "config.yaml", yaml.safe_dump(config, sort_keys=False))
        self.progress = CsvLog(self.path / "progress.csv", progress_fields, resume)
        self._logs = [self.progress]

    def csv(self, name: str, fields: list[str]) -> CsvLog:
        """Another CSV file of this run, with progress.csv's resume behaviour."""
        log = CsvLog(self.path / name, fields, self.resume)
        self._logs.append(log)
        return log

    def keep_rows_up_to(self, field: str, value: float) -> None:
        """Drops every CSV file's rows past `value` in `field` (see CsvLog.keep_rows_up_to)."""
        for log in self._logs:
            log.keep_rows_up_to(field, value)

    def log(self, row: dict) -> None:
        self.progress.log(row)

    def finish(self, summary: dict) -> None:
        for log in self._logs:
            log.close()
        write_atomically(self.path / "summary.json", json.dumps(summary, indent=2) + "\n")


def write_atomically(path: Path, text: str) -> None:
    """Writes through a temporary file and a rename: a kill leaves the old file or the new one."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)


def progress_bar(total: int, desc: str, unit: str = "step", initial: int = 0):
    """A tqdm bar on a terminal, nothing otherwise; `initial` done already (a resumed run)."""
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, initial=initial, disable=not sys.stderr.isatty())
