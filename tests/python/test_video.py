"""The replay video of a run: re-run from config.yaml, checked against summary.json, three
episodes side by side; GIF without ffmpeg; the report embeds what it finds."""

import json

import imageio.v2 as imageio
import numpy as np

from copac_cpp.experiments import report, report_page, run, video


def test_video_of_a_run_replays_it_and_writes_an_mp4(tmp_path):
    out = tmp_path / "pendulum"
    summary = run.run(
        run.parse_args(
            [
                *"--task Pendulum-v1 --method copac-no-qupdate --episodes 1 --eval-episodes 1".split(),
                *"--seed 2 --out".split(),
                str(out),
            ]
        )
    )
    video.main([str(out), "--size", "96", "--max-steps", "12"])
    info = json.loads((out / "replay.json").read_text())
    assert info["rerun_matches_summary"] is True and info["saved_last_eval"] == summary["eval_returns"][-1]
    assert info["steps"] == [12, 12, 12] and info["episode_seed"] == run.eval_seed(2)
    assert set(info["returns"]) == {"healthy", "injured", "stimulated"}
    frames = imageio.mimread(out / info["video"])
    assert info["video"] == "replay.mp4" and len(frames) == 13  # the reset frame and one per step
    assert frames[0].shape[1] == 3 * 96
    assert np.abs(frames[0].astype(int) - frames[-1].astype(int)).mean() > 0.5, "the video does not move"


def test_gif_fallback_and_the_report_embeds_replays(tmp_path):
    frames = [np.full((20, 30, 3), v, np.uint8) for v in (0, 120, 250)]
    run_dir = tmp_path / "sweep" / "runs" / "Pendulum-v1" / "copac" / "seed0"
    run_dir.mkdir(parents=True)
    path = video.write_video(frames, run_dir / "replay", fps=10, fmt="gif")
    assert path.name == "replay.gif" and len(imageio.mimread(path)) == 3
    (run_dir / "replay.json").write_text(
        json.dumps(dict(episode_seed=5, returns=dict(healthy=-1.0, injured=-9.0, stimulated=-2.0)))
    )
    out = tmp_path / "report"
    out.mkdir()
    blocks = report.replay_blocks(tmp_path / "sweep", out)
    assert blocks[-1] == (
        "video",
        "videos/Pendulum-v1_copac_seed0.gif",
        "Pendulum-v1/copac/seed0: episode seed 5, returns healthy -1.0, injured -9.0, stimulated -2.0",
    )
    assert (out / "videos" / "Pendulum-v1_copac_seed0.gif").exists()
    assert '<img src="videos/Pendulum-v1_copac_seed0.gif"' in report_page.page("t", blocks)
    mp4 = report_page.page("t", [("video", "videos/a.mp4", "caption")])
    assert '<video controls preload="metadata" src="videos/a.mp4"' in mp4
    assert report_page.markdown([("video", "videos/a.mp4", "c")]).strip() == "[video: c](videos/a.mp4)"
    assert report.replay_blocks(tmp_path / "empty", out) == []
