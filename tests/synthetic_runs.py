"""Synthetic run folders whose statistics are known, shared by the Sec. VI tests (test_results.py,
test_table1.py, test_table2.py, test_fig3_curves.py, test_report.py)."""
import json

import numpy as np

from names import PROBLEM_NAMES


def write_run(root, problem, algo, seed, final, preset="paper", profile="synthetic", steps=20_000, overrides=None):
    """A minimal complete run folder with the given final performance and a 3-test curve."""
    overrides = overrides or {}
    tag = "".join(f"-{k}{v}" for k, v in sorted(overrides.items()))
    folder = root / profile / problem / f"{algo}-{preset}{tag}" / f"seed{seed}"
    folder.mkdir(parents=True)
    meta = {"spec": {"problem": problem, "algo": algo, "preset": preset, "profile": profile, "seed": seed,
                     "steps": steps, "eval_every": steps // 2, "eval_episodes": 1, "overrides": overrides},
            "config": {"alpha": 3e-4}, "final_performance": final, "final_performance_best": final,
            "problem": {"name": problem, "family": "bullet" if problem.startswith("inverted") else "gym"},
            "versions": {"numpy": np.__version__}, "wall_time_s": 1.0, "train_time_s": 1.0, "cores": 2}
    (folder / "run.json").write_text(json.dumps(meta))
    rows = ["samples,eval_return_mean,best_return_mean,eval_returns"]
    rows += [f"{s},{v},{max(v, final / 2)},{v}" for s, v in [(0, 0.0), (steps // 2, final / 2), (steps, final)]]
    (folder / "curve.csv").write_text("\n".join(rows) + "\n")
    return folder


def synthetic(root, gaps, n=10, seed=0):
    """PD-RAC ~ N(100 + gap, 5) and every competitor ~ N(100, 5) on every problem."""
    rng = np.random.default_rng(seed)
    for problem in PROBLEM_NAMES:
        for algo in ("pdrac", "rac", "ars", "ppo_linear"):
            for s in range(n):
                shift = gaps.get(algo, 0.0)
                write_run(root, problem, algo, s, float(100 + shift + rng.normal(0, 5)))
