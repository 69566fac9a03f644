"""A mutation check of the equations' code: does the test suite catch a single-line bug?

Each mutant below changes one line of one module (a dropped factor, a swapped index, a wrong constant)
the way a typo would. For each, the repository's src/ and tests/ are copied to a temporary folder, the
line is changed there, and the tests that should catch it are run against the copy. A mutant is
*killed* when they fail, *survived* when they pass. The unchanged copy must pass the same tests first.
Prints killed / survived and exits 1 if any mutant survived; a run of every mutant writes its log,
paper/tables/mutants.md (each mutant, its change, the tests it ran and the outcome), the evidence behind
the README's "all are caught".

    python src/mutants.py                 # ./run_all.sh mutants (a side stage: minutes)
    python src/mutants.py --only ppo      # mutants whose name contains "ppo" (no log written)
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from runs.paths import REPO_ROOT


@dataclass(frozen=True)
class Mutant:
    """One single-line change and the tests that must catch it."""

    name: str
    """Short id, e.g. ``ppo-value-factor``."""
    path: str
    """File, relative to the repository root."""
    original: str
    """The exact text replaced (it must occur once in the file)."""
    mutated: str
    """What it becomes."""
    tests: tuple[str, ...]
    """pytest node ids or files (relative to the repository root) that must fail."""


POLICY = ("tests/test_policy_critic.py",)
CRITIC = ("tests/test_policy_critic.py", "tests/test_hot_loop.py::test_plain_critic_pass_equals_the_reference_one")
COMPILED = ("tests/test_compiled.py::test_compiled_learner_equals_the_reference_on_replayed_trajectories",)
COMPILED_PPO = ("tests/test_compiled.py::test_compiled_ppo_linear_equals_the_reference_on_replayed_trajectories",)
PDRAC = ("tests/test_pdrac.py", "tests/test_derivations.py")
PPO = ("tests/test_ppo_linear.py",)
ARS = ("tests/test_ars.py",)
OPTIM = ("tests/test_optim.py",)
STATS = ("tests/test_stats.py",)
CLAIMS = ("tests/test_claims.py::test_the_no_difference_claim_needs_equivalence_within_its_margin",
          "tests/test_claims.py::test_the_margin_is_never_wider_than_the_scale_our_pd_rac_reached",
          "tests/test_claims.py::test_a_pd_rac_mean_at_or_below_zero_reached_no_scale_and_nothing_is_equivalent_there")

MUTANTS = (
    # Eq. 22 and Phi (policy.py)
    Mutant("policy-sigma-dropped", "src/algorithms/policy.py",
           "return mu + self.sigma * rng.standard_normal(self.act_dim), mu",
           "return mu + rng.standard_normal(self.act_dim), mu", POLICY),
    Mutant("phi-variance", "src/algorithms/policy.py", "/ self.sigma**2", "/ self.sigma", POLICY),
    Mutant("normaliser-mean", "src/algorithms/policy.py", "self.mean = self.sum / self.count",
           "self.mean = self.sum / (self.count + 1)", POLICY),
    # Fig. 2 and Eq. 3 (critic.py)
    Mutant("critic-tanh-derivative", "src/algorithms/critic.py", "d2 = self.w3 * (1.0 - h2[0] * h2[0])",
           "d2 = self.w3 * (2.0 - h2[0] * h2[0])",
           CRITIC),
    Mutant("td-terminal-mask", "src/algorithms/critic.py",
           "return reward + (0.0 if terminated else gamma * v_next) - v_s",
           "return reward + gamma * v_next - v_s", CRITIC),
    # the compiled learner (its kernels, kernels.py)
    Mutant("compiled-normaliser", "src/algorithms/kernels.py", "z = (state[j] - mean[j]) / std[j]",
           "z = (state[j] - mean[j]) * std[j]", COMPILED),
    Mutant("compiled-sigma", "src/algorithms/kernels.py",
           "a[i] = mu[i] + sigma * eps[i]", "a[i] = mu[i] + eps[i]", COMPILED),
    Mutant("compiled-critic-backward", "src/algorithms/kernels.py",
           "grad[o_b1 + j] = _dot4(W2[j], d2) * (1.0 - hj * hj)",
           "grad[o_b1 + j] = _dot4(W2[j], d2) * (1.0 - hj)", COMPILED),
    Mutant("compiled-td-mask", "src/algorithms/kernels.py",
           "delta = reward + (0.0 if terminated else floats[F_GAMMA] * v_next) - v_s",
           "delta = reward + floats[F_GAMMA] * v_next - v_s", COMPILED),
    Mutant("compiled-phi-variance", "src/algorithms/kernels.py",
           "u = (a[i] - mu[i]) / variance", "u = (a[i] - mu[i])", COMPILED),
    Mutant("compiled-adam-eps", "src/algorithms/kernels.py", "params[i] += m[i] / (math.sqrt(v[i]) + eps) * step",
           "params[i] += m[i] / math.sqrt(v[i] + eps) * step", COMPILED),
    Mutant("compiled-periodic-rho", "src/algorithms/kernels.py",
           "acc[d] = acc[d] * rho + g[d]", "acc[d] = acc[d] + g[d]",
           COMPILED),
    Mutant("compiled-periodic-factor", "src/algorithms/kernels.py", "factor = beta * (K / floats[F_WEIGHT_SUM])",
           "factor = beta", COMPILED),
    Mutant("compiled-window-weights", "src/algorithms/kernels.py", "weights[j] = rho ** float(n - j)",
           "weights[j] = rho ** float(j)", COMPILED),
    # Eqs. 18-19 and the authors' windowed rule (pdrac.py)
    Mutant("periodic-rho", "src/algorithms/pdrac.py", "self.acc *= self.rho", "self.acc *= 1.0", PDRAC),
    Mutant("periodic-factor", "src/algorithms/pdrac.py",
           "theta[...] = self.acc * (beta * (self.K / self.weight_sum)) + self.anchor",
           "theta[...] = self.acc * beta + self.anchor", PDRAC),
    Mutant("window-weights", "src/algorithms/pdrac.py", "w = self.rho ** np.arange(n, 0, -1, dtype=np.float64)",
           "w = self.rho ** np.arange(0, n, dtype=np.float64)", PDRAC),
    # PPO-Linear's compiled batch passes (kernels.py)
    Mutant("compiled-ppo-clip-branch", "src/algorithms/kernels.py", "if ratio * adv[r] > clipped * adv[r]:",
           "if ratio * adv[r] > ratio * adv[r]:", COMPILED_PPO),
    Mutant("compiled-ppo-value-factor", "src/algorithms/kernels.py",
           "dv[r] = -2.0 * vf_coef * (v[r] - rb[r]) / minibatch",
           "dv[r] = -1.0 * vf_coef * (v[r] - rb[r]) / minibatch", COMPILED_PPO),
    Mutant("compiled-ppo-tanh-derivative", "src/algorithms/kernels.py", "d1[r, k] *= 1.0 - h1[r, k] * h1[r, k]",
           "d1[r, k] *= 1.0 - h1[r, k]", COMPILED_PPO),
    # PPO-Linear (ppo_linear.py)
    Mutant("ppo-value-factor", "src/algorithms/ppo_linear.py", "critic.backward(cache, -2.0 * cfg.vf_coef",
           "critic.backward(cache, -1.0 * cfg.vf_coef", PPO),
    Mutant("ppo-value-target", "src/algorithms/ppo_linear.py", "returns = adv + values", "returns = adv", PPO),
    Mutant("ppo-clip-branch", "src/algorithms/ppo_linear.py",
           "weight = np.where(unclipped <= clipped, ratio * adv, 0.0) / len(adv)", "weight = ratio * adv / len(adv)",
           PPO),
    # ARS (ars.py)
    Mutant("ars-discount", "src/algorithms/ars.py", "self._discount *= cfg.gamma", "self._discount *= 1.0", ARS),
    Mutant("ars-sigma-r", "src/algorithms/ars.py",
           'sigma_r = float(np.std(scores[top] if cfg.reward_std_over == "selected" else scores))',
           'sigma_r = float(np.std(scores))', ARS),
    Mutant("ars-top-directions", "src/algorithms/ars.py",
           'top = np.argsort(-scores.max(axis=1), kind="stable")[: cfg.top_directions]',
           'top = np.argsort(scores.max(axis=1), kind="stable")[: cfg.top_directions]', ARS),
    # optimisers (optim.py)
    Mutant("adam-eps-inside-sqrt", "src/algorithms/optim.py",
           "params += self.m / (np.sqrt(self.v) + self.eps) * scale",
           "params += self.m / np.sqrt(self.v + self.eps) * scale", OPTIM),
    Mutant("adam-eps-ignored", "src/algorithms/optim.py", "return Adam(size, eps=eps)", "return Adam(size)", OPTIM),
    Mutant("adam-bias-correction", "src/algorithms/optim.py",
           "scale = lr * np.sqrt(1.0 - self.beta2**self.t) / (1.0 - self.beta1**self.t)",
           "scale = lr / (1.0 - self.beta1**self.t)", OPTIM),
    # the protocol of Sec. V-C (experiment.py) and GAE (ppo_linear.py)
    Mutant("final-performance-window", "src/runs/experiment.py", "book.test_returns[-100:]", "book.test_returns[-50:]",
           ("tests/test_experiment.py",)),
    Mutant("gae-lambda", "src/algorithms/ppo_linear.py",
           "running = deltas[t] + gamma * lam * (1.0 - episode_ended[t]) * running",
           "running = deltas[t] + gamma * (1.0 - episode_ended[t]) * running", PPO),
    Mutant("compiled-adam-bias-correction", "src/algorithms/kernels.py",
           "step = lr * math.sqrt(1.0 - ADAM_BETA2 ** float(t)) / (1.0 - ADAM_BETA1 ** float(t))",
           "step = lr / (1.0 - ADAM_BETA1 ** float(t))", COMPILED),
    Mutant("ars-state-std-floor", "src/algorithms/ars.py",
           "self.applied_std[...] = np.sqrt(np.maximum(self.m2 / self.count, 1e-2))",
           "self.applied_std[...] = np.sqrt(np.maximum(self.m2 / self.count, 1.0))", ARS),
    # the statistics (stats.py) and the verdict rules (judging.py)
    Mutant("t-interval-normal-quantile", "src/analysis/stats.py",
           "half: NDArray[np.float64] = stats.t.ppf((1 + level) / 2, n - 1) * np.asarray(std)",
           "half: NDArray[np.float64] = stats.norm.ppf((1 + level) / 2) * np.asarray(std)", STATS),
    Mutant("holm-bonferroni", "src/analysis/stats.py", "running = max(running, min(1.0, (m - rank) * ps[i]))",
           "running = max(running, min(1.0, m * ps[i]))", STATS),
    Mutant("equivalence-margin", "src/analysis/judging.py",
           'margin = stats.EQUIVALENCE_MARGIN * min(abs(paper[("pdrac", problem)][0]), reached)',
           'margin = min(abs(paper[("pdrac", problem)][0]), reached)', CLAIMS),
    Mutant("equivalence-margin-paper-scale-only", "src/analysis/judging.py",
           'margin = stats.EQUIVALENCE_MARGIN * min(abs(paper[("pdrac", problem)][0]), reached)',
           'margin = stats.EQUIVALENCE_MARGIN * abs(paper[("pdrac", problem)][0])', CLAIMS),
    Mutant("equivalence-margin-negative-mean", "src/analysis/judging.py", "reached = max(mean, 0.0)",
           "reached = abs(mean)", CLAIMS),
    Mutant("zero-spread-samuelson-bound", "src/analysis/stats.py",
           "bound = half_unit * (1.0 + np.sqrt(paper_runs - 1))",
           "bound = half_unit * (1.0 + np.sqrt(paper_runs))", STATS),
    Mutant("zero-spread-rank-p", "src/analysis/stats.py",
           "p = float(math.comb(n, n_off) / math.comb(n + paper_runs, n_off))",
           "p = float(math.comb(n, n_off) / math.comb(paper_runs, n_off))", STATS),
)


def _copy_of_repo(dest: Path) -> Path:
    """src/, tests/, data/paper/, paper/tables/ and notebooks/ copied to dest (what the selected tests read)."""
    for part in ("src", "tests", "data/paper", "paper/tables", "notebooks"):
        shutil.copytree(REPO_ROOT / part, dest / part, ignore=shutil.ignore_patterns("__pycache__"))
    return dest


def _tests_pass(root: Path, tests: tuple[str, ...]) -> bool:
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "PYTHONDONTWRITEBYTECODE": "1"}
    done = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests], cwd=root,
                          env=env, capture_output=True, text=True)
    return done.returncode == 0


def apply(mutant: Mutant, root: Path) -> None:
    """Change the mutant's line in the copy at root; ValueError if the original is not there exactly once."""
    path = root / mutant.path
    text = path.read_text()
    if text.count(mutant.original) != 1:
        raise ValueError(f"mutant {mutant.name}: {mutant.original!r} occurs {text.count(mutant.original)} times "
                         f"in {mutant.path} (the code changed; update the mutant)")
    path.write_text(text.replace(mutant.original, mutant.mutated))


MUTANTS_LOG = REPO_ROOT / "paper" / "tables" / "mutants.md"


def _cell(text: str) -> str:
    """Code as a Markdown table cell: in backticks, its pipes escaped."""
    return "`" + text.replace("|", "\\|") + "`"


def log_page(outcomes: list[tuple[Mutant, bool]]) -> str:
    """paper/tables/mutants.md: every mutant, its change and tests, killed or survived (no dates or times, so
    the same code gives the same page)."""
    killed = sum(k for _, k in outcomes)
    lines = ["# The mutation check: single-line bugs in the equations' code", "",
             "Generated by `./run_all.sh mutants` (`python src/mutants.py`; not part of the main job): each mutant "
             "changes one line of a copy of src/ and runs the tests that must catch it; *killed* when they fail. "
             f"The unchanged copy passed the same tests first. **{killed} of {len(outcomes)} killed.**", "",
             "| mutant | file | line as shipped | as mutated | tests | outcome |", "|---|---|---|---|---|---|"]
    lines += [f"| {m.name} | {m.path} | {_cell(m.original)} | {_cell(m.mutated)} | {', '.join(m.tests)} | "
              f"{'killed' if k else '**survived**'} |" for m, k in outcomes]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", default="", help="run only the mutants whose name contains this text (and write "
                        "no log)")
    parser.add_argument("--log", type=Path, default=MUTANTS_LOG,
                        help="where a run of every mutant writes its log (default: %(default)s)")
    args = parser.parse_args(argv)
    chosen = [m for m in MUTANTS if args.only in m.name]
    if not chosen:
        parser.error(f"no mutant name contains {args.only!r}; names: {', '.join(m.name for m in MUTANTS)}")
    with tempfile.TemporaryDirectory() as tmp:
        baseline = _copy_of_repo(Path(tmp) / "baseline")
        for mutant in chosen:                      # every original must be there before anything is judged
            apply(mutant, _copy_of_repo(Path(tmp) / f"check-{mutant.name}"))
        selected = tuple(sorted({t for m in chosen for t in m.tests}))
        if not _tests_pass(baseline, selected):
            print("error: the unchanged code fails the selected tests; fix that first", file=sys.stderr)
            return 2
        survived, outcomes = [], []
        for i, mutant in enumerate(chosen, 1):
            root = Path(tmp) / f"check-{mutant.name}"
            killed = not _tests_pass(root, mutant.tests)
            survived += [] if killed else [mutant.name]
            outcomes.append((mutant, killed))
            verdict = "killed  " if killed else "SURVIVED"
            print(f"[{i}/{len(chosen)}] {verdict} {mutant.name}: {mutant.path}", flush=True)
    if not args.only:
        args.log.parent.mkdir(parents=True, exist_ok=True)
        args.log.write_text(log_page(outcomes))
        print(f"wrote {args.log}")
    print(f"{len(chosen) - len(survived)} of {len(chosen)} mutants killed"
          + (f"; survived: {', '.join(survived)}" if survived else ""))
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
