"""src/render_policies.py: the GIFs of the best committed policies (short episodes, a few frames, copied runs)."""
import json
import shutil
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from PIL import Image

import render_policies
from algorithms.agents import frozen_policy
from algorithms.names import ALGORITHM_NAMES, PROBLEM_NAMES
from algorithms.problems import get_problem, make_env
from analysis.runs_table import Run
from conftest import REPO_ROOT
from runs.experiment import evaluate

COMMITTED = REPO_ROOT / "data" / "results"
RUNS = ("quick/mountain_car/pdrac-paper/seed0", "quick/inverted_pendulum/pdrac-paper/seed0")
"""One Box2D-free gymnasium problem (classic control, pygame) and one pybullet problem, both short to play."""


@pytest.fixture
def data(tmp_path) -> Path:
    """A data root holding copies of two committed runs (so the test does not depend on what else is in data/)."""
    for run in RUNS:
        shutil.copytree(COMMITTED / run, tmp_path / "data" / run, ignore=shutil.ignore_patterns("checkpoint.npz"))
    return tmp_path / "data"


def unrendered_return(folder: Path) -> float:
    """The return of the run's best-so-far policy in one episode from its re-test seed, played without rendering
    by the re-test's own code (experiment.evaluate)."""
    meta = json.loads((folder / "run.json").read_text())
    with np.load(folder / "policy.npz", allow_pickle=False) as saved:
        best = {k[len("best_"):]: saved[k] for k in saved.files if k.startswith("best_")}
    env = make_env(get_problem(meta["spec"]["problem"]))
    box = env.action_space
    assert isinstance(box, gym.spaces.Box)
    policy = frozen_policy(best, box.low, box.high)
    (episode_return,), _ = evaluate(policy, env, 1, meta["seeds"]["retest_env"])
    env.close()
    return episode_return


def test_gifs_show_the_episode_the_policy_plays_without_rendering(data, tmp_path):
    out, width, max_frames = tmp_path / "gifs", 240, 5
    assert render_policies.main(["--data", str(data), "--out", str(out), "--max-frames", str(max_frames),
                                 "--width", str(width)]) == 0
    index = (out / "README.md").read_text()
    for run, frame_height in zip(RUNS, (round(width * 400 / 600), round(width * 3 / 4)), strict=True):
        _, problem, _, _ = run.split("/")
        path = out / render_policies.gif_name(problem, "pdrac")
        caption = render_policies.read_caption(path)
        expected = unrendered_return(data / run)
        assert caption["episode_return"] == expected                    # rendering did not change the episode
        assert f"return **{expected:.1f}**" in index and f"({path.name})" in index
        assert caption["run"] == run and caption["retest_mean"] == json.loads(
            (data / run / "run.json").read_text())["best_policy_retest_mean"]
        with Image.open(path) as gif:
            assert gif.n_frames == caption["frames"] == len(
                render_policies.frame_steps(caption["episode_length"], max_frames)) <= max_frames
            assert gif.width == width and frame_height < gif.height < frame_height + 50
        assert path.stat().st_size < 100_000


def test_drawing_leaves_lunar_lander_alone():
    """LunarLander adds exhaust particles (Box2D bodies) once it is told to render; they must not touch the lander."""
    folder = COMMITTED / "quick/lunar_lander/pdrac-paper/seed0"
    run_meta = json.loads((folder / "run.json").read_text())
    with np.load(folder / "policy.npz", allow_pickle=False) as saved:
        best = {k[len("best_"):]: saved[k] for k in saved.files if k.startswith("best_")}
    drawn_return, length, frames = render_policies.rendered_episode(
        get_problem("lunar_lander"), best, "compiled", run_meta["seeds"]["retest_env"], [0, 40, 80], 240)
    assert drawn_return == unrendered_return(folder) and len(frames) == 3 and length > 80
    assert frames[0].size == (240, 160)


def test_same_data_same_bytes_and_a_filtered_run_keeps_the_index(data, tmp_path):
    out = tmp_path / "gifs"
    arguments = ["--data", str(data), "--out", str(out), "--max-frames", "3", "--width", "240"]
    assert render_policies.main(arguments) == 0
    gif = out / render_policies.gif_name("mountain_car", "pdrac")
    first_gif, first_index = gif.read_bytes(), (out / "README.md").read_text()
    assert render_policies.main(arguments + ["--problems", "mountain_car"]) == 0
    assert gif.read_bytes() == first_gif
    assert (out / "README.md").read_text() == first_index           # the pendulum's entry is still there
    assert "## Inverted Pendulum" in first_index and "## Mountain Car Continuous" in first_index


def _run(problem: str, algo: str, seed: int, retest: float, steps: int = 150_000, profile: str = "quick") -> Run:
    meta = {"spec": {"problem": problem, "algo": algo, "preset": "paper", "profile": profile, "steps": steps,
                     "seed": seed}, "best_policy_retest_mean": retest}
    return Run(Path(f"{problem}/{algo}/seed{seed}"), meta, np.zeros(1), np.zeros(1), np.zeros(1))


def test_the_best_retest_of_the_chosen_profiles_wins_and_ties_go_to_the_longer_run_then_the_lower_seed():
    runs = [_run("lunar_lander", "rac", 0, 10.0), _run("lunar_lander", "rac", 1, 20.0),
            _run("lunar_lander", "rac", 2, None),
            _run("inverted_pendulum", "ars", 3, 1000.0), _run("inverted_pendulum", "ars", 1, 1000.0),
            _run("inverted_pendulum", "ars", 4, 1000.0, steps=170_000), _run("mountain_car", "ars", 0, 90.0)]
    chosen = render_policies.best_runs(runs, PROBLEM_NAMES, ALGORITHM_NAMES, ["quick"])
    assert list(chosen) == [("inverted_pendulum", "ars"), ("lunar_lander", "rac"), ("mountain_car", "ars")]
    assert chosen["lunar_lander", "rac"].meta["spec"]["seed"] == 1
    assert chosen["inverted_pendulum", "ars"].meta["spec"]["seed"] == 4
    runs.append(_run("inverted_pendulum", "ars", 0, 1000.0, steps=170_000))
    assert render_policies.best_runs(runs, ["inverted_pendulum"], ["ars"], ["quick"])["inverted_pendulum", "ars"].meta[
        "spec"]["seed"] == 0
    assert list(render_policies.best_runs(runs, ["lunar_lander"], ["ars"], ["quick"])) == []
    runs.append(_run("mountain_car", "ars", 9, 99.0, profile="claims"))
    assert render_policies.best_runs(runs, ["mountain_car"], ["ars"], ["quick"])["mountain_car", "ars"].meta[
        "spec"]["seed"] == 0


@pytest.mark.parametrize("flag, kind, valid", [("--problems", "problem", PROBLEM_NAMES),
                                              ("--algorithms", "algorithm", ALGORITHM_NAMES),
                                              ("--profiles", "profile", render_policies.REPORTED_PROFILES)])
def test_an_unknown_name_exits_2_naming_the_valid_ones(flag, kind, valid, capsys, tmp_path):
    with pytest.raises(SystemExit) as exit_:
        render_policies.main([flag, "nope", "--out", str(tmp_path)])
    assert exit_.value.code == 2
    error = capsys.readouterr().err
    assert f"unknown {kind} 'nope'" in error and all(name in error for name in valid)
    assert not list(tmp_path.iterdir())
