"""A run's checkpoint between online episodes: DIR/checkpoint/ holds the policy's learner state
(``policy.save_state``, a checksummed C++ file) and state.json, the run loop's own state (the
episode reached, the evaluation and training returns so far, patient steps, envelope events, the
wall time spent).

Each save writes policy-<episode>.bin, then state.json through a temporary file and a rename, then
removes the older policy file: state.json names a complete policy file at every instant, so a kill
at any point leaves either the previous checkpoint or the new one. Nothing else carries across
episodes: M-bar resets its task, brain and envelope (charge budget, previous stimulation) from the
episode's seed at every reset, and M-hat is rebuilt from f-hat by each calibration phase.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

STATE_FILE = "state.json"
LIST_FIELDS = ("eval_means", "eval_stds", "train_returns")


class RunCheckpoint:
    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)

    def exists(self) -> bool:
        return (self.path / STATE_FILE).is_file()

    def save(self, policy, state: dict) -> None:
        """state: episode (int) and the LIST_FIELDS lists (episode + 1, episode + 1, episode entries),
        env_steps, envelope_events, wall_s."""
        self.path.mkdir(parents=True, exist_ok=True)
        name = f"policy-{state['episode']:06d}.bin"
        policy.save_state(str(self.path / name))
        tmp = self.path / (STATE_FILE + ".tmp")
        with open(tmp, "w") as f:
            json.dump(dict(state, policy_file=name), f)
            f.flush()
            os.fsync(f.fileno())
        tmp.replace(self.path / STATE_FILE)
        for old in self.path.glob("policy-*.bin*"):
            if old.name != name:
                old.unlink(missing_ok=True)

    def load(self, policy, episodes: int) -> dict:
        """Restores the policy and returns the loop state. The files are untrusted: a malformed
        state.json or policy file raises ValueError naming the field or what differs."""
        where = self.path / STATE_FILE
        try:
            state = json.loads(where.read_text())
        except ValueError as e:
            raise ValueError(f"{where}: not a checkpoint state ({e})") from None
        if not isinstance(state, dict):
            raise ValueError(f"{where}: not a checkpoint state (a JSON object)")

        def field(name, kind):
            value = state.get(name)
            if not isinstance(value, kind) or isinstance(value, bool):
                raise ValueError(f"{where}: field {name!r} should be {kind.__name__}, got {value!r}")
            return value

        episode = field("episode", int)
        if not 1 <= episode <= episodes:
            raise ValueError(f"{where}: episode {episode} is outside this run's 1..{episodes}")
        for name, length in zip(LIST_FIELDS, (episode + 1, episode + 1, episode)):
            values = field(name, list)
            if len(values) != length or not all(isinstance(v, (int, float)) for v in values):
                raise ValueError(f"{where}: {name!r} should hold {length} numbers, holds {len(values)} entries")
        for name in ("env_steps", "envelope_events"):
            field(name, int)
        wall = state.get("wall_s")
        if not isinstance(wall, (int, float)) or isinstance(wall, bool) or not wall >= 0:
            raise ValueError(f"{where}: field 'wall_s' should be a number >= 0, got {wall!r}")
        policy_file = field("policy_file", str)
        if Path(policy_file).name != policy_file:
            raise ValueError(f"{where}: policy_file {policy_file!r} should be a file name inside {self.path}")
        try:
            policy.load_state(str(self.path / policy_file))
        except RuntimeError as e:  # corrupt, truncated, or another policy's: say how to start afresh
            raise ValueError(f"{e} (remove {self.path} to start the run afresh)") from None
        return state

    def remove(self) -> None:
        shutil.rmtree(self.path, ignore_errors=True)
