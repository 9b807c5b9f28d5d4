"""A replay video of a run: one episode under the healthy brain, the injured brain and the injured
brain with the run's learned stimulation, side by side, with the return and the stimulation trace.

    python -m copac_cpp.experiments.video RUN_DIR [--out FILE] [--size 240] [--max-steps N]

A run directory keeps no learned policy (f-hat and the calibrated critics live in the C++ agent),
so the video re-runs the run from its config.yaml: every seed is in the config and the online
phase is deterministic, and the re-run's evaluation returns are compared with the saved
summary.json (``replay.json`` records the comparison; a mismatch is reported, not hidden). The
episode is the run's first evaluation episode (seed ``eval_first_seed``), recorded after the last
online episode's evaluation and before the policy's final f-hat fit, i.e. the policy whose
evaluation is the last point of the learning curve. ``demo`` records it from the live run instead.

Writes RUN_DIR/replay.mp4 (H.264 through imageio-ffmpeg) or, without ffmpeg, RUN_DIR/replay.gif,
and RUN_DIR/replay.json (returns of the three episodes, steps, the check against the summary).
Frames come from copac_cpp.rendering (MuJoCo tasks headless through EGL; Pendulum and LunarLander
through Gymnasium's renderers).
"""

from __future__ import annotations

import argparse
import json
import tempfile
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from copac_cpp import _core, rendering
from copac_cpp.coprocessor import recorder
from copac_cpp.experiments import run as run_module

PANELS = ("healthy brain", "injured brain", "injured + learned stimulation")
COLOURS = ((40, 120, 40), (170, 60, 50), (40, 80, 190))
STIM_COLOURS = ((40, 80, 190), (230, 140, 20), (120, 60, 160), (20, 150, 150), (200, 60, 140), (100, 100, 100))


@dataclass
class Episode:
    """One recorded episode: frames (uint8 H x W x 3), per-step rewards and applied stimulations."""

    frames: list = field(default_factory=list)
    rewards: list = field(default_factory=list)
    stimulation: list = field(default_factory=list)

    @property
    def total(self) -> float:
        return float(np.sum(self.rewards))


def record_episode(mdp, task_id: str, policy, seed: int, size: int, max_steps: int | None) -> Episode:
    """Steps ``mdp`` from ``seed`` with ``policy`` (evaluation mode; None: no stimulation) and
    draws the world after reset and after every step."""
    frames = rendering.frame_source(mdp.task, task_id, size=size)
    episode = Episode()
    obs = mdp.reset(seed)
    record = recorder(mdp)
    if policy is not None:
        policy.perceive(None, record())
    episode.frames.append(_fit(frames(None), size))
    stim_dim = mdp.stim_dim
    while max_steps is None or len(episode.rewards) < max_steps:
        stim = np.zeros(stim_dim) if policy is None else policy.act(obs, False)
        obs, reward, terminated, truncated, info = mdp.step(stim)
        episode.rewards.append(float(reward))
        episode.stimulation.append(np.asarray(info["applied_stimulation"], dtype=float))
        episode.frames.append(_fit(frames(info["world_action"]), size))
        if policy is not None:
            policy.perceive(info["world_action"], record(), terminated or truncated)
        if terminated or truncated:
            break
    frames.close()
    return episode


def _fit(frame: np.ndarray, size: int) -> np.ndarray:
    """A frame scaled to size x size (Gymnasium's 2-D renderers draw 500 x 500 or 600 x 400)."""
    from PIL import Image

    if frame.shape[:2] == (size, size):
        return frame
    image = Image.fromarray(frame)
    scale = size / max(image.size)
    image = image.resize((max(1, round(image.size[0] * scale)), max(1, round(image.size[1] * scale))))
    canvas = Image.new("RGB", (size, size), (255, 255, 255))
    canvas.paste(image, ((size - image.size[0]) // 2, (size - image.size[1]) // 2))
    return np.asarray(canvas)


def compose(episodes: list[Episode], title: str, size: int, amplitude: float) -> list[np.ndarray]:
    """The video's frames: the three worlds side by side; below, the return so far of each (one
    line each) and the learned stimulation's channels (the third episode) over the episode."""
    from PIL import Image, ImageDraw

    steps = max(len(e.rewards) for e in episodes)
    width, header, plot_h = size * len(episodes), 18, 120
    height = header * 2 + size + 2 * plot_h
    returns = [np.concatenate([[0.0], np.cumsum(e.rewards)]) for e in episodes]
    low = min(float(r.min()) for r in returns)
    high = max(float(r.max()) for r in returns)
    if high - low < 1e-9:
        high = low + 1.0
    stim = np.array(episodes[-1].stimulation) if episodes[-1].stimulation else np.zeros((0, 1))

    def x_of(t: int) -> float:
        return 40 + (width - 50) * t / max(1, steps)

    def y_in(value: float, lo: float, hi: float, top: int) -> float:
        return top + plot_h - 14 - (plot_h - 24) * (value - lo) / (hi - lo)

    out = []
    for t in range(steps + 1):
        image = Image.new("RGB", (width, height), (255, 255, 255))
        draw = ImageDraw.Draw(image)
        draw.text((4, 2), title, fill=(0, 0, 0))
        for k, (e, name) in enumerate(zip(episodes, PANELS)):
            frame = e.frames[min(t, len(e.frames) - 1)]
            image.paste(Image.fromarray(frame), (k * size, 2 * header))
            done = min(t, len(e.rewards))
            draw.text((k * size + 4, header + 2), f"{name}: return {returns[k][done]:.1f}", fill=COLOURS[k])
        # return so far
        top = 2 * header + size
        draw.text((4, top + 2), f"return so far (step {t} of {steps})", fill=(0, 0, 0))
        draw.text((4, top + 14), f"{high:.0f}", fill=(90, 90, 90))
        draw.text((4, top + plot_h - 26), f"{low:.0f}", fill=(90, 90, 90))
        for k, r in enumerate(returns):
            points = [(x_of(i), y_in(r[i], low, high, top)) for i in range(min(t, len(r) - 1) + 1)]
            if len(points) > 1:
                draw.line(points, fill=COLOURS[k], width=2)
        # the learned stimulation (after the envelope), one line per channel, in [-amplitude, amplitude]
        top += plot_h
        draw.text(
            (4, top + 2),
            f"learned stimulation, {stim.shape[1]} channel(s), " f"[-{amplitude:g}, {amplitude:g}] after the envelope",
            fill=(0, 0, 0),
        )
        zero = y_in(0.0, -amplitude, amplitude, top)
        draw.line([(x_of(0), zero), (x_of(steps), zero)], fill=(200, 200, 200))
        for c in range(stim.shape[1]):
            n = min(t, stim.shape[0])
            points = [(x_of(i + 1), y_in(stim[i, c], -amplitude, amplitude, top)) for i in range(n)]
            if len(points) > 1:
                draw.line(points, fill=STIM_COLOURS[c % len(STIM_COLOURS)], width=2)
        out.append(np.asarray(image))
    return out


def write_video(frames: list[np.ndarray], path_stem: Path, fps: int, fmt: str = "auto") -> Path:
    """MP4 through imageio-ffmpeg when it is installed (or fmt="mp4"), else an animated GIF."""
    import imageio.v2 as imageio

    if fmt in ("auto", "mp4"):
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            if fmt == "mp4":
                raise RuntimeError("MP4 needs imageio-ffmpeg (pip install imageio-ffmpeg); use --format gif") from None
        else:
            path = path_stem.with_suffix(".mp4")
            # even sizes for H.264's yuv420p; macro_block_size=1 keeps the size as composed
            frames = [f[: f.shape[0] // 2 * 2, : f.shape[1] // 2 * 2] for f in frames]
            imageio.mimwrite(path, frames, fps=fps, codec="libx264", quality=7, macro_block_size=1)
            return path
    path = path_stem.with_suffix(".gif")
    from PIL import Image

    images = [Image.fromarray(f) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=max(20, round(1000 / fps)), loop=0)
    return path


def record(
    args,
    policy,
    placement,
    brain: str,
    envelope,
    out_stem: Path,
    size: int = 240,
    max_steps: int | None = None,
    fmt: str = "auto",
    checked: dict | None = None,
) -> dict:
    """Records the three episodes of the run ``args`` with ``policy`` and writes the video;
    returns replay.json's content."""
    seed = run_module.eval_seed(args.seed)
    episodes = []
    for lesion, acting in ((0.0, None), (args.lesion, None), (args.lesion, policy)):
        mdp = run_module.coprocessor_mdp(args, brain, lesion, envelope, placement)
        episodes.append(record_episode(mdp, args.task, acting, seed, size, max_steps))
    title = (
        f"{args.task}, lesion {args.lesion}, d = {args.stim_dim}, {args.method}, "
        f"seed {args.seed}, episode seed {seed}"
    )
    fps = rendering.render_fps(mdp.task)
    path = write_video(compose(episodes, title, size, envelope.amplitude), out_stem, fps, fmt)
    info = dict(
        video=path.name,
        task=args.task,
        method=args.method,
        lesion=args.lesion,
        stim_dim=args.stim_dim,
        episode_seed=seed,
        fps=fps,
        steps=[len(e.rewards) for e in episodes],
        returns=dict(zip(("healthy", "injured", "stimulated"), (e.total for e in episodes))),
        truncated_at=max_steps,
        **(checked or {}),
    )
    (out_stem.parent / "replay.json").write_text(json.dumps(info, indent=2) + "\n")
    return info


def load_run_args(run_dir: Path):
    """The run's configuration, read back from its config.yaml (experiments/config.py)."""
    return run_module.parse_args(["--config", str(run_dir / "config.yaml"), "--out", str(run_dir)])


def replay_run(run_dir: Path, size: int = 240, max_steps: int | None = None, fmt: str = "auto") -> dict:
    """Re-runs the run of ``run_dir`` (into a scratch directory), records the video there and
    checks the re-run against the saved summary."""
    args = load_run_args(run_dir)
    saved = json.loads((run_dir / "summary.json").read_text())
    recorded = {}

    def on_last_evaluation(policy, placement, brain, envelope):
        recorded["context"] = (policy, placement, brain, envelope)
        recorded["info"] = record(args, policy, placement, brain, envelope, run_dir / "replay", size, max_steps, fmt)

    with tempfile.TemporaryDirectory() as scratch:
        rerun = run_module.run(replace(args, out=scratch), on_last_evaluation=on_last_evaluation)
    same = bool(np.allclose(rerun["eval_returns"], saved["eval_returns"], rtol=1e-9, atol=1e-9))
    info = recorded["info"]
    info.update(
        rerun_matches_summary=same, rerun_last_eval=rerun["eval_returns"][-1], saved_last_eval=saved["eval_returns"][-1]
    )
    (run_dir / "replay.json").write_text(json.dumps(info, indent=2) + "\n")
    return info


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", help="a run directory (config.yaml, summary.json) of experiments.run")
    parser.add_argument("--size", type=int, default=240, help="pixels of each world panel (square)")
    parser.add_argument("--max-steps", type=int, default=None, help="record at most this many steps per episode")
    parser.add_argument("--format", choices=("auto", "mp4", "gif"), default="auto")
    args = parser.parse_args(argv)
    run_dir = Path(args.run_dir)
    if not (run_dir / "config.yaml").exists() or not (run_dir / "summary.json").exists():
        raise SystemExit(f"video: error: {run_dir} has no config.yaml and summary.json of a finished run")
    if args.size < 16:
        raise SystemExit(f"video: error: --size should be >= 16, got {args.size}")
    try:
        info = replay_run(run_dir, args.size, args.max_steps, args.format)
    except _core.RenderUnavailable as e:
        raise SystemExit(f"video: error: {e}") from None
    r = info["returns"]
    print(
        f"{run_dir / info['video']}: healthy {r['healthy']:.1f}, injured {r['injured']:.1f}, "
        f"stimulated {r['stimulated']:.1f} (episode seed {info['episode_seed']}, {max(info['steps'])} steps)"
    )
    if not info["rerun_matches_summary"]:
        print(
            f"warning: the re-run's evaluation returns differ from summary.json (last: "
            f"{info['rerun_last_eval']:.3f} vs {info['saved_last_eval']:.3f}); the video shows the re-run's policy"
        )
    else:
        print("the re-run reproduced summary.json's evaluation returns exactly")


if __name__ == "__main__":
    main()
