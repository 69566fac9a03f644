"""src/runs/experiment.py (Sec. V-C): one run end to end: determinism, every problem x algorithm x preset,
the final performance (mean of the last 100 test episodes), the re-tested best policy, parameter snapshots,
and committed runs rerunning byte-identically from their spec."""
import json

import numpy as np
import pytest

from algorithms.problems import PROBLEMS
from conftest import REPO_ROOT
from runs.experiment import RunSpec, run
from training_runs import _folder, _train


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


@pytest.mark.parametrize("algo", ["pdrac", "ars"])
def test_the_best_policy_is_retested_on_fresh_episodes(algo):
    """run.json's best_policy_retest_* is the saved best policy played again, from the run's
    own retest seed stream; replaying policy.npz's best_* arrays independently gives the same returns."""
    from algorithms.policy import FrozenLinearPolicy
    from algorithms.problems import derive_seeds, get_problem, make_env
    from runs.experiment import evaluate

    spec = RunSpec(problem="inverted_pendulum", algo=algo, steps=3000, eval_every=1000, eval_episodes=2,
                   best_retest_episodes=4, seed=1)
    result = run(spec)
    best = {k[len("best_"):]: v for k, v in result.parameters.items() if k.startswith("best_")}
    env = make_env(get_problem("inverted_pendulum"))
    replayed, _ = evaluate(FrozenLinearPolicy(best, env.action_space.low, env.action_space.high),
                           env, 4, derive_seeds(1).retest_env)
    assert result.summary["best_policy_retest_episodes"] == 4
    assert result.summary["best_policy_retest_mean"] == pytest.approx(np.mean(replayed), rel=1e-12)
    assert result.summary["best_policy_retest_std"] == pytest.approx(np.std(replayed), rel=1e-9, abs=1e-9)
    assert run(spec).summary["best_policy_retest_mean"] == result.summary["best_policy_retest_mean"]


@pytest.mark.parametrize("algo", ["pdrac", "ppo_linear", "ars"])
def test_parameters_are_a_snapshot_that_later_training_leaves_alone(algo):
    """policy.npz's best_* arrays are the policy at the best test: agent.parameters() shares no memory
    with the live agent (once the normaliser's running sums did, so best_obs_sum was the final sum)."""
    from algorithms.problems import derive_seeds, get_problem, make_env
    from runs.experiment import new_agent

    spec = RunSpec(problem="inverted_pendulum", algo=algo, steps=4000, seed=3)
    agent = new_agent(spec, make_env(get_problem(spec.problem)), derive_seeds(spec.seed))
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


@pytest.mark.slow
@pytest.mark.parametrize("folder", ["medium/mountain_car/pdrac-authors/seed1", "quick/mountain_car/rac-paper/seed2"])
def test_a_committed_run_reruns_byte_identically_from_its_spec(tmp_path, folder):
    """data/results/ is reproducible: a shipped run, rerun from its run.json spec with this code, gives the same
    curve.csv and policy.npz byte for byte (MountainCar runs take seconds; every shipped run is made the same way)."""
    from runs.experiment import config_record
    from runs.folders import write_run

    shipped = REPO_ROOT / "data" / "results" / folder
    if not (shipped / "run.json").exists():
        pytest.skip(f"{shipped} is not shipped in this checkout")
    spec = RunSpec(**json.loads((shipped / "run.json").read_text())["spec"])
    import datetime as dt

    write_run(tmp_path, config_record(spec), run(spec), dt.datetime.now(dt.UTC), 0.0, [])
    for name in ("curve.csv", "policy.npz"):
        assert (tmp_path / name).read_bytes() == (shipped / name).read_bytes(), name


def test_a_run_that_raises_closes_its_envs(monkeypatch):
    """experiment.run closes the train and test envs however its loop ends, a diverging run included."""
    from algorithms.optim import RunDiverged
    from runs import experiment

    closed = []

    def tracked_env(problem):
        env = make_env_for_test(problem)
        original = env.close
        env.close = lambda: (closed.append(env), original())[1]
        return env

    make_env_for_test = experiment.make_env
    monkeypatch.setattr(experiment, "make_env", tracked_env)
    spec = RunSpec(problem="inverted_pendulum", algo="rac", preset="paper", steps=5_000, eval_every=1_000,
                   eval_episodes=1, best_retest_episodes=1, seed=0, overrides={"alpha": 1e10, "beta": 1e300})
    with pytest.raises(RunDiverged):
        run(spec)
    assert len(closed) == 2
