"""Synthetic run folders whose statistics are known, shared by the Sec. VI tests (test_runs_table.py,
test_table1.py, test_table2.py, test_fig3_curves.py, test_report.py), and runs in memory for the control
experiments' tests (retested_runs)."""
import json
from pathlib import Path

import numpy as np

from algorithms.names import PAPER_PROBLEMS
from analysis.runs_table import Run
from runs.folders import DIGESTED_FILES, policy_bytes, sha256_hex


def retested_runs(values) -> list[Run]:
    """Runs in memory whose best policy so far, re-tested, scored ``values`` (by seed): what the 5M control
    experiments judge (authors_switches.py, code_history.py)."""
    return [Run(Path(f"seed{i}"), {"best_policy_retest_mean": float(v), "spec": {"seed": i}}, np.zeros(1),
                np.zeros(1), np.zeros(1)) for i, v in enumerate(values)]


def final_runs(values) -> list[Run]:
    """Runs in memory whose current policy's final performance is ``values`` (by seed): what the matched control's
    comparisons judge (code_history.step_size_comparisons)."""
    return [Run(Path(f"seed{i}"), {"final_performance": float(v), "spec": {"seed": i}}, np.zeros(1), np.zeros(1),
                np.zeros(1)) for i, v in enumerate(values)]


def write_run(root, problem, algo, seed, final, preset="paper", profile="synthetic", steps=20_000, overrides=None):
    """A minimal complete run folder with the given final performance: a 3-test curve (test returns 0, final / 2,
    final; each test's one episode returns ``final``, so the final performance is what curve.csv says), a
    policy.npz, and run.json with the digests of both (a loader checks them)."""
    overrides = overrides or {}
    tag = "".join(f"-{k}{v}" for k, v in sorted(overrides.items()))
    folder = root / profile / problem / f"{algo}-{preset}{tag}" / f"seed{seed}"
    folder.mkdir(parents=True)
    rows = ["samples,eval_return_mean,best_return_mean,best_samples,eval_returns"]
    rows += [f"{s},{v},{max(v, final / 2)},{s},{final}" for s, v in [(0, 0.0), (steps // 2, final / 2), (steps, final)]]
    (folder / "curve.csv").write_text("\n".join(rows) + "\n")
    (folder / "policy.npz").write_bytes(policy_bytes({"theta": np.zeros(2), "best_theta": np.ones(2)}))
    meta = {"spec": {"problem": problem, "algo": algo, "preset": preset, "profile": profile, "seed": seed,
                     "steps": steps, "eval_every": steps // 2, "eval_episodes": 1, "overrides": overrides},
            "config": {"alpha": 3e-4}, "final_performance": final, "final_performance_best": final,
            "best_policy_retest_mean": final,
            "problem": {"name": problem, "family": "bullet" if problem.startswith("inverted") else "gym"},
            "versions": {"numpy": np.__version__}, "wall_time_s": 1.0, "train_time_s": 1.0, "cores": 2}
    write_meta(folder, meta)
    return folder


def write_meta(folder, meta):
    """run.json of a synthetic run, with the digests of the folder's curve.csv and policy.npz as they are now."""
    meta = {**meta, "digests": {name: sha256_hex((folder / name).read_bytes()) for name in DIGESTED_FILES}}
    (folder / "run.json").write_text(json.dumps(meta))


def synthetic(root, gaps, n=10, seed=0, problems=PAPER_PROBLEMS):
    """PD-RAC ~ N(100 + gap, 5) and every competitor ~ N(100, 5) on each of ``problems`` (the paper's six)."""
    rng = np.random.default_rng(seed)
    for problem in problems:
        for algo in ("pdrac", "rac", "ars", "ppo_linear"):
            for s in range(n):
                shift = gaps.get(algo, 0.0)
                write_run(root, problem, algo, s, float(100 + shift + rng.normal(0, 5)))
