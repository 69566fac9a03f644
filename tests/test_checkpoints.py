"""Checkpoints are data (npz + JSON header, no pickle), resume bit-identically, refuse what is not theirs."""
import io
import json
import os
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import verify
from runs import checkpoints
from runs.experiment import RunPaused, RunSpec, checkpoint_progress, run
from runs.folders import RunFolderError, format_curve
from runs.provenance import blas_core


def _paused_run(spec: RunSpec, path, after_asks: int = 3):
    """Run ``spec`` until should_pause says yes on its ``after_asks``-th question; the checkpoint is at ``path``."""
    asks = {"n": 0}

    def should_pause():
        asks["n"] += 1
        return asks["n"] >= after_asks

    with pytest.raises(RunPaused) as paused:
        run(spec, checkpoint_path=path, should_pause=should_pause)
    return paused.value.samples


@pytest.mark.slow
@pytest.mark.parametrize("algo,preset,learner", [("rac", "paper", "compiled"), ("pdrac", "paper", "compiled"),
                                                 ("pdrac", "authors", "compiled"), ("pdrac", "paper", "reference"),
                                                 ("rac", "authors", "reference"), ("ars", "paper", "compiled"),
                                                 ("ars", "authors", "reference"),
                                                 ("ppo_linear", "authors", "compiled")])
def test_every_algorithm_resumes_from_a_data_checkpoint_bit_identically(tmp_path, algo, preset, learner):
    overrides = {"learner": learner, **({"n_directions": 4, "top_directions": 2} if algo == "ars" else {}),
                 **({"horizon": 512, "minibatch_size": 64} if algo == "ppo_linear" else {})}
    spec = RunSpec(problem="lunar_lander", algo=algo, preset=preset, steps=6_000, eval_every=1_500, eval_episodes=1,
                   best_retest_episodes=2, overrides=overrides)
    path = tmp_path / "checkpoint.npz"
    assert _paused_run(spec, path) > 0
    with np.load(path, allow_pickle=False) as data:             # plain arrays only
        assert all(data[name].dtype != object for name in data.files)
    resumed, whole = run(spec, checkpoint_path=path), run(spec)
    assert format_curve(resumed.curve) == format_curve(whole.curve)
    assert list(resumed.parameters) == list(whole.parameters)       # one key order: policy.npz byte for byte
    for key, value in whole.parameters.items():
        np.testing.assert_array_equal(resumed.parameters[key], value, err_msg=key)
    assert resumed.summary["best_policy_retest_mean"] == whole.summary["best_policy_retest_mean"]


@pytest.mark.parametrize("algo", ["pdrac", "ppo_linear", "ars"])
def test_a_checkpoint_is_small_and_tells_how_far_its_run_is(tmp_path, algo):
    spec = RunSpec(problem="bipedal_walker", algo=algo, preset="authors", steps=4_000, eval_every=1_000,
                   eval_episodes=1, best_retest_episodes=1)
    path = tmp_path / "checkpoint.npz"
    samples = _paused_run(spec, path)
    assert path.stat().st_size < 1_000_000
    done, seconds = checkpoint_progress(path)                   # what the campaign's ledger reads of it
    assert done == samples > 0 and seconds > 0
    path.write_bytes(path.read_bytes()[:100])
    assert checkpoint_progress(path) is None


def _checkpoint(tmp_path):
    spec = RunSpec(problem="inverted_pendulum", algo="pdrac", steps=4_000, eval_every=1_000, eval_episodes=1,
                   best_retest_episodes=1)
    path = tmp_path / "checkpoint.npz"
    _paused_run(spec, path)
    return spec, path


def _rewrite(path, edit):
    """Load a checkpoint's entries, let ``edit(header, arrays)`` change them, write it back."""
    with np.load(path, allow_pickle=False) as data:
        arrays = {name: data[name] for name in data.files}
    header = json.loads(arrays.pop("__header__").tobytes().decode())
    edit(header, arrays)
    buffer = io.BytesIO()
    np.savez(buffer, __header__=np.frombuffer(json.dumps(header).encode(), dtype=np.uint8), **arrays)
    path.write_bytes(buffer.getvalue())


def test_foreign_truncated_tampered_and_pickled_checkpoints_are_refused_and_kept(tmp_path):
    spec, path = _checkpoint(tmp_path)
    good = path.read_bytes()
    other = RunSpec(problem="inverted_pendulum", algo="pdrac", steps=4_000, eval_every=1_000, eval_episodes=1,
                    best_retest_episodes=1, seed=1)
    with pytest.raises(RunFolderError, match="different config"):
        run(other, checkpoint_path=path)
    path.write_bytes(good[: len(good) // 2])                       # truncated
    with pytest.raises(RunFolderError, match="corrupt or not a checkpoint"):
        run(spec, checkpoint_path=path)
    assert path.read_bytes() == good[: len(good) // 2]            # left as it was
    path.write_bytes(pickle.dumps({"config_hash": "x"}))           # a pickle is never loaded
    with pytest.raises(RunFolderError, match="corrupt or not a checkpoint"):
        run(spec, checkpoint_path=path)
    tamperings = [
        lambda h, a: a.__setitem__("agent.policy.theta", np.zeros(3)),                         # wrong shape...
        lambda h, a: a.__setitem__("agent.critic.params", a["agent.critic.params"].astype(np.float32)),  # ...dtype
        lambda h, a: h["objects"]["agent"]["fields"].pop("samples"),                            # a missing field
        lambda h, a: h["objects"]["agent"]["fields"].__setitem__("extra", 1),                   # an unknown one
        lambda h, a: h.__setitem__("schema_version", 99),
        lambda h, a: a.__setitem__("agent.rng", np.array([1.0])) or h["objects"]["agent"]["fields"].__setitem__(
            "rng", {"array": "agent.rng"}),                                                    # not an RNG state
    ]
    for tamper in tamperings:
        path.write_bytes(good)
        _rewrite(path, tamper)
        tampered = path.read_bytes()
        with pytest.raises(RunFolderError):
            run(spec, checkpoint_path=path)
        assert path.read_bytes() == tampered


def test_an_object_array_is_refused_without_being_unpickled(tmp_path):
    path = tmp_path / "checkpoint.npz"
    buffer = io.BytesIO()
    np.savez(buffer, __header__=np.frombuffer(b'{"schema_version": 1}', dtype=np.uint8),
             evil=np.array([object()], dtype=object))
    path.write_bytes(buffer.getvalue())
    with pytest.raises(checkpoints.CheckpointError, match="corrupt or not a checkpoint"):
        checkpoints.load(path)


class _Before:
    """An object as an older version kept it: with a scratch buffer."""

    def __init__(self):
        self.theta, self._buf, self.k = np.arange(3.0), np.zeros(3), 2


class _After:
    """The same object once the buffer is gone; checkpoints of the older version name it retired."""

    RETIRED_FIELDS = ("_buf",)

    def __init__(self):
        self.theta, self.k = np.zeros(3), 0


def test_a_retired_scratch_field_of_an_older_checkpoint_is_ignored_and_an_unknown_one_refused():
    """A checkpoint written before a scratch buffer was dropped still restores (the committed checkpoints of
    paused campaign runs hold such buffers); a field the class does not retire is still refused."""
    arrays = {}
    tree = checkpoints.capture(_Before(), "x", arrays)
    tree["object"] = "_After"
    after = _After()
    checkpoints.restore(after, tree, arrays, "x")
    assert after.k == 2 and after.theta.tolist() == [0.0, 1.0, 2.0]
    tree["fields"]["_other"] = 1
    with pytest.raises(checkpoints.CheckpointError, match=r"unknown \['_other'\]"):
        checkpoints.restore(_After(), tree, arrays, "x")


OLD_CHECKPOINTS = Path(__file__).resolve().parent / "old_checkpoints"
"""Paused checkpoints written by the code of commit 80045d3, before scratch buffers were retired and the compiled
path became hooks (old_checkpoints/make_old_checkpoints.py says how): the format of the campaign's committed ones."""
OLD_CHECKPOINT_BLAS = {"ars": "SkylakeX"}
"""The OpenBLAS kernel the ARS checkpoint was made on: ARS's update sums on numpy's BLAS, whose kernel follows the CPU
(paper/errata.md E21), so its first 4,000 samples rerun to the bit only on that kernel."""


@pytest.mark.parametrize("algo,preset", [("rac", "paper"), ("pdrac", "authors"), ("ars", "paper"),
                                         ("ppo_linear", "paper")])
def test_a_checkpoint_of_the_older_code_resumes_into_the_uninterrupted_run(tmp_path, algo, preset):
    """Today's code resumes the older code's checkpoint (retired scratch and all) and ends where an uninterrupted
    run of today's code ends: the same curve, parameters and final performance, to the bit. ARS's case runs on the
    kernel its checkpoint was made on: in a child process with OPENBLAS_CORETYPE set where this process runs
    another (as verify.py reruns such a run), skipped only where this machine cannot run that kernel."""
    core = OLD_CHECKPOINT_BLAS.get(algo)
    if core is not None and blas_core().lower() != core.lower():
        if not verify.kernel_available(core):
            pytest.skip(f"the ARS checkpoint was made on the BLAS kernel {core}, which this machine cannot run")
        child = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                                f"{__file__}::test_a_checkpoint_of_the_older_code_resumes_into_the_uninterrupted_run"
                                f"[{algo}-{preset}]"], capture_output=True, text=True,
                               env={**os.environ, "OPENBLAS_CORETYPE": core}, cwd=Path(__file__).parent)
        assert child.returncode == 0, child.stdout[-3000:]
        return
    spec = RunSpec(problem="inverted_pendulum", algo=algo, preset=preset, seed=1, steps=6000, eval_every=2000,
                   eval_episodes=1, best_retest_episodes=2)
    path = tmp_path / "checkpoint.npz"
    path.write_bytes((OLD_CHECKPOINTS / f"inverted_pendulum-{algo}-{preset}.npz").read_bytes())
    assert 4000 <= checkpoint_progress(path)[0] < 6000
    resumed, whole = run(spec, checkpoint_path=path, checkpoint_every=1000), run(spec)
    assert format_curve(resumed.curve) == format_curve(whole.curve)
    assert resumed.parameters.keys() == whole.parameters.keys()
    assert all(np.array_equal(resumed.parameters[k], whole.parameters[k]) for k in whole.parameters)
    assert resumed.summary["final_performance"] == whole.summary["final_performance"]
    assert resumed.summary["resumed_at_samples"] == [checkpoint_progress(OLD_CHECKPOINTS /
                                                                         f"inverted_pendulum-{algo}-{preset}.npz")[0]]


def test_the_committed_checkpoints_of_paused_runs_restore_into_this_code():
    """Every checkpoint under data/ (a paused 5M run of the claims campaign, the switch experiment, the MuJoCo
    control or the code history, resumed on another machine) loads into the agent this code builds from the run's
    spec, retired scratch and all."""
    import authors_switches
    import code_history
    import mujoco_control
    from algorithms.problems import derive_seeds, get_problem
    from analysis.campaign_plan import PROBLEMS, claim_specs
    from runs.experiment import DEFAULT_OUT, load_checkpoint
    from runs.folders import run_folder

    others = [*authors_switches.switch_cells(range(10)).values(),
              *authors_switches.switch_cells(range(10), reverse=True).values(),
              *mujoco_control.control_cells(range(10)).values(),
              *code_history.history_cells(list(range(10))).values()]
    specs = {run_folder(DEFAULT_OUT, spec): spec
             for spec in [*claim_specs(PROBLEMS, range(10)), *(spec for group in others for spec in group)]}
    for path in sorted(DEFAULT_OUT.rglob("checkpoint.npz")):
        spec = specs[path.parent]
        agent, *_ = load_checkpoint(path, spec, get_problem(spec.problem), derive_seeds(spec.seed))
        assert agent.samples > 0, path
