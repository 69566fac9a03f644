"""Sec. V-C: runs end to end through the per-problem CLI, their files, determinism and bad input."""
import csv
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO_ROOT
from experiment import RunSpec, run
from records import CURVE_COLUMNS, format_curve, run_folder
from problems import PROBLEMS
from sweep import main as sweep_main

SMALL = ["--steps", "1200", "--eval-every", "600", "--eval-episodes", "2", "--best-retest-episodes", "2", "--quiet",
         "--workers", "1"]


def main(problem, argv):
    return sweep_main(argv, problem=problem)


def _train(tmp_path, *extra, problem="inverted_pendulum"):
    return main(problem, ["--out", str(tmp_path), "--algo", "pdrac", "--seed", "0", *SMALL, *extra])


def _folder(tmp_path, algo="pdrac", seed=0, tag=""):
    return tmp_path / "custom" / "inverted_pendulum" / f"{algo}-paper{tag}" / f"seed{seed}"


@pytest.mark.parametrize("algo", ["pdrac", "rac"])
def test_run_folder_contents(tmp_path, algo):
    assert _train(tmp_path, "--algo", algo) == 0
    folder = _folder(tmp_path, algo)
    rows = list(csv.DictReader(open(folder / "curve.csv")))
    assert list(rows[0]) == list(CURVE_COLUMNS)
    assert [int(r["samples"]) for r in rows] == [0, 600, 1200]          # a test at 0 and every 600 samples
    assert all(len(r["eval_returns"].split(";")) == 2 and len(r["eval_lengths"].split(";")) == 2 for r in rows)
    meta = json.loads((folder / "run.json").read_text())
    assert meta["spec"]["algo"] == algo and meta["spec"]["seed"] == 0 and meta["spec"]["steps"] == 1200
    assert meta["env_id"] == "InvertedPendulumBulletEnv-v0"
    assert meta["config"]["alpha"] == 3e-4 and meta["config"]["beta"] == 3e-5
    if algo == "pdrac":
        assert meta["config"]["rho"] == 0.95 and meta["config"]["K"] == 5
    returns = [float(x) for r in rows for x in r["eval_returns"].split(";")]
    assert meta["final_performance"] == pytest.approx(np.mean(returns[-100:]))
    for key in ("versions", "git_commit", "wall_time_s", "samples_per_second", "host", "cores", "config_hash"):
        assert key in meta
    assert meta["versions"]["gymnasium"] == "1.4.0"
    policy = np.load(folder / "policy.npz")
    assert policy["W"].shape == (1, 5) and policy["b"].shape == (1,)
    assert not any(p.name.startswith(".") for p in folder.iterdir())    # no temporary files left


def test_same_seed_gives_byte_identical_curve_and_policy(tmp_path):
    assert _train(tmp_path / "a", "--seed", "2") == 0
    assert _train(tmp_path / "b", "--seed", "2") == 0
    a, b = _folder(tmp_path / "a", seed=2), _folder(tmp_path / "b", seed=2)
    assert (a / "curve.csv").read_bytes() == (b / "curve.csv").read_bytes()
    pa, pb = np.load(a / "policy.npz"), np.load(b / "policy.npz")
    for key in pa.files:
        np.testing.assert_array_equal(pa[key], pb[key])
    assert _train(tmp_path / "c", "--seed", "3") == 0
    assert (_folder(tmp_path / "c", seed=3) / "curve.csv").read_bytes() != (a / "curve.csv").read_bytes()


def test_overrides_land_in_config_and_folder_name(tmp_path):
    assert _train(tmp_path, "--rho", "1.0", "--K", "3") == 0
    meta = json.loads((_folder(tmp_path, tag="-K3-rho1.0") / "run.json").read_text())
    assert meta["config"]["rho"] == 1.0 and meta["config"]["K"] == 3
    assert meta["spec"]["overrides"] == {"rho": 1.0, "K": 3}


def test_complete_run_is_skipped_and_a_different_config_is_refused(tmp_path, capsys):
    assert _train(tmp_path) == 0
    folder = _folder(tmp_path)
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    assert _train(tmp_path) == 0
    assert "1 were already" in capsys.readouterr().out
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before
    # Same folder, another evaluation schedule (part of the config, not of the folder name): refused.
    assert main("inverted_pendulum", ["--out", str(tmp_path), "--algo", "pdrac", "--seed", "0", "--steps", "1200",
                                      "--eval-every", "400", "--eval-episodes", "2", "--quiet"]) == 1
    assert "different config" in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before


def test_foreign_config_hash_is_refused(tmp_path, capsys):
    assert _train(tmp_path) == 0
    folder = _folder(tmp_path)
    meta = json.loads((folder / "run.json").read_text())
    meta["config_hash"] = "0123456789abcdef"
    (folder / "run.json").write_text(json.dumps(meta))
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    assert _train(tmp_path) == 1
    assert "different config" in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before


def test_corrupt_run_json_is_named_and_kept(tmp_path, capsys):
    assert _train(tmp_path) == 0
    meta_path = _folder(tmp_path) / "run.json"
    meta_path.write_text("{ not json")
    assert _train(tmp_path) == 1
    err = capsys.readouterr().err
    assert str(meta_path) in err and "corrupt" in err
    assert meta_path.read_text() == "{ not json"


def test_incomplete_folder_is_rerun(tmp_path):
    folder = _folder(tmp_path)
    folder.mkdir(parents=True)
    (folder / "curve.csv").write_text("half a file")
    assert _train(tmp_path) == 0
    assert (folder / "run.json").exists()
    assert (folder / "curve.csv").read_text().startswith("samples,")


@pytest.mark.parametrize("args, message", [
    (["--algo", "ppo"], "unknown algorithm ppo; valid algorithms: pdrac, rac, ars, ppo_linear (or all)"),
    (["--algo", "rac,nope"], "unknown algorithm nope; valid algorithms: pdrac, rac, ars, ppo_linear (or all)"),
    (["--preset", "magic"], "unknown preset magic; valid presets: paper, authors (or all)"),
    (["--seeds", "3-1"], "malformed --seeds 3-1: use non-negative integers and ranges"),
    (["--seeds", "a,b"], "malformed --seeds a,b"),
    (["--seed", "1", "--seeds", "0-2"], "give --seed or --seeds, not both"),
    (["--workers", "0"], "--workers must be >= 1"),
    (["--backend", "slurm"], "invalid choice: slurm (choose from local, ray)"),
    (["--address", "127.0.0.1:6379"], "--address goes with --backend ray"),
    (["--profile", "huge"], "invalid choice: huge (choose from smoke, quick, medium, paper, claims, control)"),
    (["--rho", "1.5"], "rho must lie in (0, 1]"),
    (["--rho", "0"], "rho must lie in (0, 1]"),
    (["--K", "0"], "K must be an integer >= 1"),
    (["--alpha=-1e-4"], "alpha must be > 0"),
    (["--steps", "0"], "steps must be a positive integer"),
    (["--seed=-3"], "seed must be a non-negative integer"),
    (["--algo", "rac", "--rho", "0.9"], "rho is not a hyper-parameter of rac"),
    (["--algo", "ars", "--alpha", "0.1"], "alpha is not a hyper-parameter of ars"),
    (["--algo", "pdrac,ars", "--rho", "0.9"], "rho is not a hyper-parameter of ars"),
    (["--set", "nonsense=1"], "--set takes FIELD=VALUE with FIELD one of pdracs hyper-parameters"),
    (["--set", "terminal_mask=maybe"], "--set terminal_mask: cannot read maybe as bool"),
    (["--set", "actor_rule=magic"], "unknown actor_rule magic; valid actor_rules: periodic, windowed"),
    (["--set", "optimizer=adam"], "the periodic rule (Eqs. 18-19) re-anchors theta with plain steps"),
    (["--algo", "ars", "--set", "top_directions=99"], "top_directions (99) must not exceed n_directions (60)"),
    (["--algo", "ppo_linear", "--set", "clip=1.5"], "clip must lie in (0, 1)"),
])
def test_bad_input_exits_non_zero_naming_valid_choices(tmp_path, capsys, args, message):
    with pytest.raises(SystemExit) as exit_info:
        main("inverted_pendulum", ["--out", str(tmp_path), "--quiet", "--algo", "pdrac", *args])
    assert exit_info.value.code == 2
    err = " ".join(capsys.readouterr().err.replace("'", "").split())
    assert message in err
    assert not any(tmp_path.iterdir())                                   # nothing written


def test_unwritable_output_folder_fails_before_training(tmp_path, capsys):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    assert main("inverted_pendulum", ["--out", str(blocker / "runs"), "--seed", "0", *SMALL]) == 1
    assert "cannot write to output folder" in capsys.readouterr().err
    assert blocker.read_text() == "not a folder"


SMOKE_OVERRIDES = {  # small enough that 400 samples include learning steps of every algorithm
    "pdrac": {}, "rac": {},
    "ars": {"n_directions": 2, "top_directions": 1, "rollout_horizon": 50},
    "ppo_linear": {"horizon": 128, "minibatch_size": 32, "epochs": 2},
}


@pytest.mark.parametrize("problem", sorted(PROBLEMS))
@pytest.mark.parametrize("preset", ["paper", "authors"])
def test_every_problem_trains_every_algorithm_under_both_presets(problem, preset):
    for algo, overrides in SMOKE_OVERRIDES.items():
        result = run(RunSpec(problem=problem, algo=algo, preset=preset, steps=400, eval_every=400,
                             eval_episodes=1, best_retest_episodes=1, overrides=overrides))
        assert [row["samples"] for row in result.curve] == [0, 400]
        assert all(np.all(np.isfinite(v)) for v in result.parameters.values())
        assert np.isfinite(result.summary["final_performance"])
        if algo == "ars":
            assert result.parameters["iterations"] >= 1


def test_curve_format_is_stable():
    row = {c: 0 for c in CURVE_COLUMNS}
    row.update(samples=10, eval_return_mean=0.1, eval_returns=[0.1, 1e-17], eval_lengths=[3, 1000])
    assert format_curve([row]).splitlines()[1] == "10,0,0,0.1,0,0,0,0,0,0,0.1;1e-17,3;1000"


def test_run_folder_layout():
    spec = RunSpec(problem="mountain_car", algo="rac", seed=4, profile="quick", overrides={"beta": 1e-4})
    folder = run_folder(REPO_ROOT, spec).relative_to(REPO_ROOT).as_posix()
    assert folder == "quick/mountain_car/rac-paper-beta0.0001/seed4"


def test_script_help_and_end_to_end(tmp_path):
    script = REPO_ROOT / "src" / "train_inverted_pendulum.py"
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    help_text = subprocess.run([sys.executable, str(script), "--help"], capture_output=True, text=True,
                               check=True, env=env).stdout
    for flag in ("--algo", "--preset", "--profile", "--seed", "--seeds", "--steps", "--eval-every",
                 "--eval-episodes", "--best-retest-episodes", "--workers", "--backend", "--address",
                 "--checkpoint-every", "--out", "--rho", "--K", "--set"):
        assert flag in help_text
    done = subprocess.run([sys.executable, str(script), "--algo", "rac", "--seed", "0", "--out", str(tmp_path), *SMALL],
                          capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    assert "1 of 1 runs complete" in done.stdout
    assert (_folder(tmp_path, "rac") / "run.json").exists()


@pytest.mark.parametrize("algo", ["pdrac", "ars"])
def test_the_best_policy_is_retested_on_fresh_episodes(algo):
    """Issue 11 A.2: run.json's best_policy_retest_* is the saved best policy played again, from the run's
    own retest seed stream; replaying policy.npz's best_* arrays independently gives the same returns."""
    from experiment import evaluate
    from policy import FrozenLinearPolicy
    from problems import derive_seeds, get_problem, make_env

    spec = RunSpec(problem="inverted_pendulum", algo=algo, steps=3000, eval_every=1000, eval_episodes=2,
                   best_retest_episodes=4, seed=1)
    result = run(spec)
    best = {k[len("best_"):]: v for k, v in result.parameters.items() if k.startswith("best_")}
    env = make_env(get_problem("inverted_pendulum"))
    replayed, _ = evaluate(FrozenLinearPolicy(best, env.action_space.low, env.action_space.high, compiled=False),
                           env, 4, derive_seeds(1).retest_env)
    assert result.summary["best_policy_retest_episodes"] == 4
    assert result.summary["best_policy_retest_mean"] == pytest.approx(np.mean(replayed), rel=1e-12)
    assert result.summary["best_policy_retest_std"] == pytest.approx(np.std(replayed), rel=1e-9, abs=1e-9)
    assert run(spec).summary["best_policy_retest_mean"] == result.summary["best_policy_retest_mean"]


@pytest.mark.parametrize("algo", ["pdrac", "ppo_linear", "ars"])
def test_parameters_are_a_snapshot_that_later_training_leaves_alone(algo):
    """policy.npz's best_* arrays are the policy at the best test: agent.parameters() shares no memory
    with the live agent (once the normaliser's running sums did, so best_obs_sum was the final sum)."""
    from experiment import _new_agent
    from problems import derive_seeds, get_problem, make_env

    spec = RunSpec(problem="inverted_pendulum", algo=algo, steps=4000, seed=3)
    agent = _new_agent(spec, make_env(get_problem(spec.problem)), derive_seeds(spec.seed))
    agent.train(2000)
    snapshot = agent.parameters()
    copies = {k: v.copy() for k, v in snapshot.items()}
    agent.train(2000)
    assert all(np.array_equal(snapshot[k], copies[k]) for k in snapshot)
    assert not all(np.array_equal(snapshot[k], v) for k, v in agent.parameters().items())


def test_final_performance_is_the_mean_of_the_last_100_test_episodes():
    """Sec. V-C: with 21 tests x 6 episodes = 126 test episodes, the first 26 are not in the mean."""
    result = run(RunSpec(problem="inverted_pendulum", algo="rac", steps=2000, eval_every=100, eval_episodes=6,
                         best_retest_episodes=1))
    returns = [x for row in result.curve for x in row["eval_returns"]]
    assert len(returns) == 126 and result.summary["final_performance_episodes"] == 100
    assert result.summary["final_performance"] == pytest.approx(np.mean(returns[26:]), rel=1e-12)
    assert result.summary["final_performance"] != pytest.approx(np.mean(returns), rel=1e-9)


@pytest.mark.parametrize("folder", ["medium/mountain_car/pdrac-authors/seed1", "quick/mountain_car/rac-paper/seed2"])
def test_a_committed_run_reruns_byte_identically_from_its_spec(tmp_path, folder):
    """data/results/ is reproducible: a shipped run, rerun from its run.json spec with this code, gives the same
    curve.csv and policy.npz byte for byte (MountainCar runs take seconds; every shipped run is made the same way)."""
    from experiment import config_record
    from records import write_run

    shipped = REPO_ROOT / "data" / "results" / folder
    if not (shipped / "run.json").exists():
        pytest.skip(f"{shipped} is not shipped in this checkout")
    spec = RunSpec(**json.loads((shipped / "run.json").read_text())["spec"])
    import datetime as dt

    write_run(tmp_path, config_record(spec), run(spec), dt.datetime.now(dt.UTC), 0.0, [])
    for name in ("curve.csv", "policy.npz"):
        assert (tmp_path / name).read_bytes() == (shipped / name).read_bytes(), name
