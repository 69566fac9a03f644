"""The compiled learner (compiled.py) against the numpy reference it replaces.

The reference path (``learner="reference"``) is the oracle. Both paths compute the same floating-point
steps, but numpy's BLAS sums in its own order and the compiled code in loop order, so they agree to
rounding (about 1e-16 per operation), not to the bit. Two checks:

* **Replayed trajectories, all six problems.** The reference agent trains on the real env while its
  transitions are recorded; the compiled agent then learns from exactly those transitions (same
  states, rewards, ends; same noise). Parameters and returns must agree to 1e-10 relative after
  5,000 samples, under both presets, for RAC and PD-RAC with both actor rules.
* **Closed loop.** Both agents act in their own env. On InvertedPendulum, LunarLander, MountainCar
  and BipedalWalker the 5,000-sample runs agree to 1e-10 as well.

Where a 1e-16 difference is amplified, the two paths part, as would any two implementations that
round differently: on InvertedDoublePendulum and InvertedPendulumSwingup pybullet's double-precision
dynamics (the swinging pendulum is chaotic) multiply it by about 10 every 500 samples in closed
loop, and on InvertedDoublePendulum under the paper preset the plain-SGD learning itself does so
even on a replayed trajectory. Those comparisons stop where both paths are still at rounding level
(SHORTER), and test_the_gap_grows_from_rounding_level shows that the gap starts at 1e-16 and grows,
which a bug (a gap that is large from the start) would not do.

A third check holds the compiled path to itself: the committed runs and the campaign's 5M runs must
rerun byte-identically, so test_the_compiled_numerics_are_those_of_the_committed_runs compares short
runs on every problem with hashes recorded from the code that made them (compiled_fingerprints.py),
and test_the_compiled_numerics_do_not_depend_on_the_cpu asks for the same hashes with numpy's,
OpenBLAS's and numba's CPU-specific kernels switched off (the machines of a campaign differ).
"""
import dataclasses
import inspect
import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from algorithms.agents import ALGORITHMS
from algorithms.problems import PROBLEMS, derive_seeds, get_problem, make_env
from compiled_fingerprints import FINGERPRINTS, fingerprint
from runs.experiment import RunSpec, evaluate, resolve_config

STEPS = 5_000
"""Samples of a compiled-vs-reference comparison: several episode ends on every problem (the longest
episodes are truncated at 999 steps on MountainCar, 1,600 on BipedalWalker), 1,000 of PD-RAC's
periodic updates (K = 5), two of PPO-Linear's full batches."""
ARS_STEPS = 10_000
"""ARS's comparisons are longer: its updates come every 2N episodes."""
SHORTER = {("closed", "inverted_double_pendulum"): 1_000, ("closed", "inverted_pendulum_swingup"): 1_000,
           ("replay", "inverted_double_pendulum", "paper"): 2_000}
"""Comparisons that stop early (see the module docstring), with their length."""
CASES = [("rac", "paper", {}), ("rac", "authors", {}), ("pdrac", "paper", {}), ("pdrac", "authors", {}),
         ("pdrac", "authors", {"window_off_by_one": False})]
"""(algorithm, preset, overrides): RAC, the periodic rule (paper), the windowed rule with and without
the authors' off-by-one (authors: Adam, no terminal mask, critic loss scale 2, linear schedule)."""


class Recorder(gym.Wrapper):
    """Records what a real env returns, for ``Replayer``."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.log: list = []

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.log.append((np.array(obs), info))
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.log.append((np.array(obs), reward, terminated, truncated, info))
        return obs, reward, terminated, truncated, info


class Replayer:
    """Plays back a Recorder's log whatever actions it is given (the spaces are the real env's)."""

    def __init__(self, recorder: Recorder) -> None:
        self.observation_space, self.action_space = recorder.observation_space, recorder.action_space
        self.unwrapped = recorder.unwrapped
        self._log = iter(recorder.log)

    def reset(self, **kwargs):
        return next(self._log)

    def step(self, action):
        assert np.isfinite(action).all()
        return next(self._log)


def _agent(env, problem: str, algo: str, preset: str, learner: str, overrides: dict, steps: int = STEPS):
    spec = RunSpec(problem=problem, algo=algo, preset=preset, steps=steps, overrides={**overrides, "learner": learner})
    seeds = derive_seeds(5)
    return ALGORITHMS[algo][1](env, resolve_config(spec), np.random.default_rng(seeds.agent), seeds.train_env, steps)


def assert_same_learning(compiled, reference) -> None:
    a, b = compiled.parameters(), reference.parameters()
    assert a.keys() == b.keys()
    for key in a:
        scale = float(np.max(np.abs(b[key]))) if np.size(b[key]) else 0.0
        np.testing.assert_allclose(a[key], b[key], rtol=1e-10, atol=1e-10 * scale, err_msg=key)
    np.testing.assert_allclose(compiled.finished_episode_returns, reference.finished_episode_returns, rtol=1e-10)


@pytest.mark.slow
@pytest.mark.parametrize("problem", sorted(PROBLEMS))
@pytest.mark.parametrize("algo,preset,overrides", CASES)
def test_compiled_learner_equals_the_reference_on_replayed_trajectories(problem, algo, preset, overrides):
    steps = SHORTER.get(("replay", problem, preset), STEPS)
    recorder = Recorder(make_env(get_problem(problem)))
    reference = _agent(recorder, problem, algo, preset, "reference", overrides, steps)
    reference.train(steps)
    compiled = _agent(Replayer(recorder), problem, algo, preset, "compiled", overrides, steps)
    compiled.train(steps // 3)                  # two calls: the state carried between them is exact too
    compiled.train(steps - steps // 3)
    assert_same_learning(compiled, reference)


@pytest.mark.slow
@pytest.mark.parametrize("problem", sorted(PROBLEMS))
@pytest.mark.parametrize("algo,preset,overrides", CASES[:4])
def test_compiled_learner_equals_the_reference_in_closed_loop(problem, algo, preset, overrides):
    steps = SHORTER.get(("closed", problem), STEPS)
    agents = [_agent(make_env(get_problem(problem)), problem, algo, preset, learner, overrides, steps)
              for learner in ("compiled", "reference")]
    for agent in agents:
        agent.train(steps)
    assert_same_learning(*agents)


@pytest.mark.slow
@pytest.mark.parametrize("problem", sorted(PROBLEMS))
@pytest.mark.parametrize("preset", ["paper", "authors"])
def test_compiled_ppo_linear_equals_the_reference_on_replayed_trajectories(problem, preset):
    """compiled.py's batch passes (values, log-probabilities, the epochs of Adam steps) against
    ppo_linear.py's numpy: two batches of 2,048 samples, 640 minibatch steps of each optimiser."""
    recorder = Recorder(make_env(get_problem(problem)))
    reference = _agent(recorder, problem, "ppo_linear", preset, "reference", {})
    reference.train(STEPS)
    compiled = _agent(Replayer(recorder), problem, "ppo_linear", preset, "compiled", {})
    compiled.train(STEPS // 3)
    compiled.train(STEPS - STEPS // 3)
    assert_same_learning(compiled, reference)


@pytest.mark.parametrize("mode,problem", [("closed", "inverted_pendulum_swingup"),
                                          ("replay", "inverted_double_pendulum")])
def test_the_gap_grows_from_rounding_level(mode, problem):
    """Why SHORTER stops early: the gap starts at rounding level and grows (a bug's would start large)."""
    recorder = Recorder(make_env(get_problem(problem)))
    reference = _agent(recorder, problem, "rac", "paper", "reference", {})
    reference_thetas = []
    for _ in range(8):
        reference.train(1_000)
        reference_thetas.append(reference.policy.theta.copy())
    env = Replayer(recorder) if mode == "replay" else make_env(get_problem(problem))
    compiled = _agent(env, problem, "rac", "paper", "compiled", {})
    gaps = []
    for theta in reference_thetas:
        compiled.train(1_000)
        gaps.append(np.max(np.abs(compiled.policy.theta - theta)) / np.max(np.abs(theta)))
    assert gaps[0] < 1e-13 and gaps[-1] > 100 * gaps[0], gaps


@pytest.mark.slow
@pytest.mark.parametrize("algo,preset", [("ars", "paper"), ("ars", "authors")])
@pytest.mark.parametrize("problem", ["inverted_pendulum", "mountain_car", "lunar_lander"])
def test_compiled_ars_steps_equal_the_reference(problem, algo, preset):
    agents = [_agent(make_env(get_problem(problem)), problem, algo, preset, learner, {}, ARS_STEPS)
              for learner in ("compiled", "reference")]
    for agent in agents:
        agent.train(ARS_STEPS)
    assert_same_learning(*agents)


@pytest.mark.parametrize("algo", ["pdrac", "ppo_linear", "ars"])
def test_compiled_test_episodes_equal_the_reference(algo):
    problem = "lunar_lander"
    agent = _agent(make_env(get_problem(problem)), problem, algo, "paper", "reference", {})
    agent.train(5_000)
    returns = {}
    for learner in ("compiled", "reference"):
        agent.config = dataclasses.replace(agent.config, learner=learner)    # same policy, the other path
        returns[learner] = evaluate(agent, make_env(get_problem(problem)), 3, 11)
    np.testing.assert_allclose(returns["compiled"][0], returns["reference"][0], rtol=1e-10)
    assert returns["compiled"][1] == returns["reference"][1]


@pytest.mark.parametrize("learner", ["compiled", "reference"])
@pytest.mark.parametrize("problem", ["inverted_pendulum", "lunar_lander"])
def test_a_diverging_run_stops_with_a_clear_error(problem, learner):
    from algorithms.optim import RunDiverged

    agent = _agent(make_env(get_problem(problem)), problem, "rac", "paper", learner, {"alpha": 1e10, "beta": 1e300})
    with pytest.raises(RunDiverged, match=r"diverged at sample \d+: non-finite .*alpha=1e\+10, beta=1e\+300"):
        agent.train(STEPS)


@pytest.mark.parametrize("problem,algo,preset,overrides", sorted(FINGERPRINTS))
def test_the_compiled_numerics_are_those_of_the_committed_runs(problem, algo, preset, overrides):
    """A speed-up of compiled.py may not change one bit: the fingerprints were recorded from the code
    that made the committed runs and the campaign's started 5M runs (tests/compiled_fingerprints.py)."""
    assert fingerprint(problem, algo, preset, overrides) == FINGERPRINTS[(problem, algo, preset, overrides)]


def _numerics_elsewhere() -> dict[str, str]:
    """Environment variables that make this machine compute as an older one would: numpy without its
    run-time SIMD kernels (X86_V3 = AVX2, X86_V4 = AVX-512, ...), OpenBLAS with its Prescott (SSE3)
    kernels, numba compiling for a generic x86-64 instead of this CPU."""
    from runs.provenance import cpu_simd_features

    return {"NPY_DISABLE_CPU_FEATURES": " ".join(cpu_simd_features()), "OPENBLAS_CORETYPE": "Prescott",
            "NUMBA_CPU_NAME": "generic"}


@pytest.mark.slow
def test_the_compiled_numerics_do_not_depend_on_the_cpu(tmp_path):
    """The committed runs were made on several machines and are rerun on others: the compiled path's
    bits must not depend on the CPU's instruction set. A run under _numerics_elsewhere must give the
    recorded fingerprints: one case per algorithm and optimiser (the numpy reference path fails this:
    its BLAS and numpy's SIMD tanh and exp change with the CPU). ARS's update is the exception (errata E21): its
    np.tensordot follows OpenBLAS's kernel, which InvertedPendulum's shapes do not show and LunarLander's do."""
    cases = [("lunar_lander", "rac", "authors", ()), ("mountain_car", "pdrac", "paper", ()),
             ("inverted_pendulum", "ars", "paper", ()), ("inverted_pendulum", "ppo_linear", "paper", ()),
             ("bipedal_walker", "ppo_linear", "authors", ())]
    script = ("import sys; sys.path[:0] = [sys.argv[1], sys.argv[2]]\n"
              "from compiled_fingerprints import fingerprint\n"
              f"print(' '.join(fingerprint(*case) for case in {cases!r}))\n")
    tests = Path(__file__).resolve().parent
    env = {**os.environ, **_numerics_elsewhere(), "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    done = subprocess.run([sys.executable, "-c", script, str(tests), str(tests.parent / "src")], env=env,
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stdout.split() == [FINGERPRINTS[case] for case in cases]


def test_the_kernels_critic_offsets_are_critic_param_shapes_layout():
    """The kernels' one copy of the critic's layout (kernels._critic_offsets) starts each block where
    critic.param_shapes puts it, for the paper's widths and for odd ones."""
    from algorithms import kernels
    from algorithms.critic import param_count, param_shapes

    for obs_dim, hidden in ((4, (64, 64)), (24, (64, 64)), (3, (5, 7))):
        sizes = [int(np.prod(shape)) for shape in param_shapes(obs_dim, hidden)]
        starts = np.cumsum(sizes)[:-1]
        assert kernels._critic_offsets.py_func(obs_dim, *hidden) == tuple(int(s) for s in starts)
        assert sum(sizes) == param_count(obs_dim, hidden)


@pytest.mark.parametrize("algo,preset,overrides", [("rac", "paper", {}), ("rac", "authors", {}),
                                                   ("pdrac", "paper", {}), ("pdrac", "authors", {})])
def test_the_explicit_state_round_trips_and_is_what_the_compiled_path_carries(algo, preset, overrides):
    """Each object the compiled path mirrors (the critic, both optimisers, the actor rule of each kind) exposes its
    state through state() / load_state(): after a short compiled run, loading one agent's state into a fresh agent
    of the same spec gives it the same state; state() hands out the arrays themselves; a rule names its KIND."""
    spec = RunSpec(problem="inverted_pendulum", algo=algo, preset=preset, steps=600,
                   overrides={**overrides, "learner": "compiled"})
    seeds = derive_seeds(3)

    def agent():
        return ALGORITHMS[algo][1](make_env(get_problem("inverted_pendulum")), resolve_config(spec),
                                   np.random.default_rng(seeds.agent), seeds.train_env, 600)

    first, second = agent(), agent()
    first.train(300)
    assert first.critic.state()["params"] is first.critic.params
    rule_state = first.actor_rule.state()
    assert first.actor_rule.KIND in ("rac", "periodic", "windowed")
    second.critic.load_state(first.critic.state())
    second.critic_optimizer.load_state(first.critic_optimizer.state())
    second.actor_rule.load_state(rule_state)
    for name in ("params", "grad"):
        np.testing.assert_array_equal(second.critic.state()[name], first.critic.state()[name])
    moments = first.critic_optimizer.state()
    assert set(moments) == ({"m", "v", "t"} if first.config.optimizer == "adam" else set())
    for key, value in rule_state.items():
        if isinstance(value, np.ndarray):
            np.testing.assert_array_equal(second.actor_rule.state()[key], value)
        elif key != "optimizer":
            assert second.actor_rule.state()[key] == value


@pytest.mark.parametrize("algo", ["rac", "pdrac", "ars", "ppo_linear"])
def test_attach_replaces_exactly_the_declared_hooks_and_a_checkpoint_saves_no_function(algo):
    """compiled.attach puts on an instance exactly the methods its class hierarchy lists in HOOKS (so a checkpoint
    skips all of them and saves no code); a second attach is refused; a stray function is refused by capture."""
    from algorithms import compiled
    from runs import checkpoints

    spec = RunSpec(problem="inverted_pendulum", algo=algo, preset="paper", steps=300)
    seeds = derive_seeds(0)
    agent = ALGORITHMS[algo][1](make_env(get_problem("inverted_pendulum")), resolve_config(spec),
                                np.random.default_rng(seeds.agent), seeds.train_env, 300)
    owners = [agent, *([agent.stats] if algo == "ars" else [])]
    for owner in owners:
        functions = {name for name, value in vars(owner).items() if inspect.isroutine(value)}
        assert functions == set(checkpoints._declared(owner, "HOOKS")), type(owner).__name__
    arrays = {}
    checkpoints.capture(agent, "agent", arrays)                # no TypeError: every hook is skipped
    with pytest.raises(ValueError, match="compiled path already"):
        compiled.attach(agent)
    agent.stray = lambda: None
    with pytest.raises(TypeError, match="a function is code"):
        checkpoints.capture(agent, "agent", {})


def test_each_hook_record_is_typed_as_the_reference_methods_it_replaces() -> None:
    """The compiled agents are Learners by the type checker, not by convention: compiled.py builds each hook record
    (StepwiseHooks, PPOHooks, ARSHooks, StatsHooks) from its kernels, and here the same records are built from the
    reference classes' own bound methods; mypy (tests/test_lint.py, which checks this annotated test) holds both to
    the records' field types. At run time each record's fields are exactly the HOOKS its class declares."""
    import dataclasses

    from algorithms import compiled
    from algorithms.ars import ARS
    from algorithms.ppo_linear import PPOLinear
    from algorithms.rac import StepwiseActorCritic
    from runs import checkpoints

    def reference(algo: str) -> object:
        spec = RunSpec(problem="inverted_pendulum", algo=algo, preset="paper", steps=300,
                       overrides={"learner": "reference"})
        seeds = derive_seeds(0)
        return ALGORITHMS[algo][1](make_env(get_problem("inverted_pendulum")), resolve_config(spec),
                                   np.random.default_rng(seeds.agent), seeds.train_env, 300)

    stepwise, ppo, ars = reference("pdrac"), reference("ppo_linear"), reference("ars")
    assert isinstance(stepwise, StepwiseActorCritic) and isinstance(ppo, PPOLinear) and isinstance(ars, ARS)
    Record = compiled.StepwiseHooks | compiled.PPOHooks | compiled.ARSHooks | compiled.StatsHooks
    records: list[tuple[object, Record]] = [
               (stepwise, compiled.StepwiseHooks(stepwise.train, stepwise.deterministic_action)),
               (ppo, compiled.PPOHooks(ppo.deterministic_action, ppo.sample_action, ppo.batch_values,
                                       ppo.batch_log_probs, ppo.update_epochs)),
               (ars, compiled.ARSHooks(ars.policy_action)),
               (ars.stats, compiled.StatsHooks(ars.stats.add_and_apply_one))]
    for owner, record in records:
        assert {f.name for f in dataclasses.fields(record)} == set(checkpoints._declared(owner, "HOOKS")), owner
