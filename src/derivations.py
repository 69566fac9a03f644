"""Sec. III-A/B: numerical checks of the derivations (Eqs. 3, 8-9, 11, 15-19, 22; Fig. 2).

Each check prints one line: PASS/FAIL, its name, the equation, the max error and the tolerance.
A check either asserts that two things agree (max error <= tolerance) or, for an inconsistency in
the paper recorded in paper/errata.md, that the paper's literal formula disagrees with the
consistent one (max error > tolerance), so that the erratum is a measured fact.

    python src/derivations.py            # print the table, write paper/tables/derivations.md and .json
    python src/derivations.py --no-write # print only

Exit status 1 if any check fails.

Length: over 400 lines, a check per derivation in Sec. III's order, so that a reviewer follows the section
in one file beside the notebook.
"""
from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

from algorithms.agents import ALGORITHMS
from algorithms.critic import MLPCritic, td_error
from algorithms.optim import PlainStep
from algorithms.pdrac import (
    PDRACConfig,
    PeriodicPrimalDualRule,
    closed_form_update,
    dual_mu,
    dual_objective,
    exponential_weights,
    period_weights,
)
from algorithms.policy import LinearGaussianPolicy
from algorithms.problems import derive_seeds, get_problem, make_env
from algorithms.rac import RACConfig, RegularGradientStep, StepwiseActorCritic
from runs.paths import REPO_ROOT

RHOS = (0.5, 0.9, 0.95, 1.0)
HORIZONS = (0, 1, 4, 20, 100)


@dataclass(frozen=True)
class Check:
    """The outcome of one derivation check."""

    name: str
    equation: str
    max_error: float
    tolerance: float
    expect: str
    """``match`` (passes when max_error <= tolerance) or ``differ`` (an erratum: max_error > tolerance)."""
    note: str

    @property
    def passed(self) -> bool:
        ok = self.max_error <= self.tolerance
        return ok if self.expect == "match" else (not ok)

    @property
    def bound(self) -> str:
        """The error as a decade bound ("< 1e-15", ">= 1e-3"): its digits depend on the CPU's BLAS path, the
        decade does not, so the generated table is the same on every machine."""
        if self.max_error == 0.0:
            return "0"
        exponent = int(np.floor(np.log10(self.max_error)))
        return f"< 1e{exponent + 1}" if self.expect == "match" else f">= 1e{exponent}"

    def summary(self) -> str:
        """One machine-independent line (the error as a decade), for the notebook's committed outputs."""
        return f"{'PASS' if self.passed else 'FAIL'}  {self.name}: {self.equation}, max error {self.bound}"

    def line(self) -> str:
        relation = "<=" if self.expect == "match" else ">"
        return (f"{'PASS' if self.passed else 'FAIL'}  {self.name:<30s} {self.equation:<24s} "
                f"max err {self.max_error:9.2e} (want {relation} {self.tolerance:.2g})  {self.note}")


def _history(rng: np.random.Generator, t: int, d: int = 6):
    """A random history of t+1 parameters, gradients and objective values (the dual's data)."""
    return rng.standard_normal((t + 1, d)), rng.standard_normal((t + 1, d)), rng.standard_normal(t + 1)


def _numerical_maximiser(objective, x0: np.ndarray) -> np.ndarray:
    """argmax objective by BFGS on -objective with finite-difference gradients (no closed form used)."""
    res = minimize(lambda x: -objective(x), x0, method="BFGS", options={"gtol": 1e-11, "maxiter": 10_000})
    return res.x


def _relative_error(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(b))))


def _gradient(tensor) -> np.ndarray:
    """The gradient autograd left on a leaf tensor, as numpy (AssertionError if backward did not reach it)."""
    assert tensor.grad is not None, "backward() did not reach this tensor"
    return tensor.grad.numpy()


def _eq8_objective(x, x0, xs, grads, f_values, mu):
    """Eq. 8: the arithmetic-average dual, (1/(k+1)) sum_i [f_i + g_i^T (x - x_i)] - mu ||x - x0||^2."""
    return float(np.mean(f_values + np.einsum("id,id->i", grads, x[None, :] - xs)) - mu * np.sum((x - x0) ** 2))


# ----------------------------------------------------------------------------- Sec. III-A
def check_eq17_is_eq11_maximiser(beta: float = 0.1, seed: int = 0) -> Check:
    """scipy's maximiser of Eq. 11 (mu_t = S_t / (2 beta (t+1))) equals the closed form of Eq. 17."""
    rng = np.random.default_rng(seed)
    err = 0.0
    for rho in RHOS:
        for t in HORIZONS:
            thetas, grads, J = _history(rng, t)
            theta0 = thetas[0]
            mu = dual_mu(t, rho, beta)
            found = _numerical_maximiser(lambda th: dual_objective(th, theta0, thetas, grads, J, rho, mu),  # noqa: B023
                                         theta0 + rng.standard_normal(theta0.shape))
            err = max(err, _relative_error(found, closed_form_update(theta0, grads, rho, beta)))
    return Check("eq17-maximises-eq11", "Eq. 11 -> Eq. 17", err, 1e-5, "match",
                 f"scipy BFGS, rho in {RHOS}, t in {HORIZONS}")


def check_eq15_as_printed(beta: float = 0.1, seed: int = 1) -> Check:
    """Eq. 15's mu_t = 1 / (2 t (t+1)) does not give Eq. 17 (the text after Eq. 16 does)."""
    rng = np.random.default_rng(seed)
    err = 0.0
    for rho in RHOS:
        for t in HORIZONS[1:]:
            _, grads, _ = _history(rng, t)
            theta0 = np.zeros(grads.shape[1])
            mu15 = 1.0 / (2.0 * t * (t + 1))
            maximiser15 = theta0 + (exponential_weights(t + 1, rho) @ grads) / (2.0 * mu15)  # d l / d theta = 0
            err = max(err, _relative_error(maximiser15, closed_form_update(theta0, grads, rho, beta)))
    return Check("eq15-as-printed", "Eq. 15 vs Eq. 17", err, 1e-3, "differ",
                 "erratum E3: Eq. 15 simplifies to 1/(2t(t+1)) and contradicts Eq. 17")


def check_rho1_is_arithmetic_average(beta: float = 0.1, seed: int = 2) -> Check:
    """With rho = 1, Eq. 11 is (t+1) x Eq. 8 and both are maximised by x0 + beta sum_i g_i (Eq. 17)."""
    rng = np.random.default_rng(seed)
    err = 0.0
    for t in HORIZONS:
        xs, grads, f = _history(rng, t)
        x0 = xs[0]
        mu8 = 1.0 / (2.0 * beta * (t + 1))                   # Eq. 8's mu_k
        probe = rng.standard_normal(x0.shape)
        scale = abs(dual_objective(probe, x0, xs, grads, f, 1.0, dual_mu(t, 1.0, beta))) + 1.0
        err = max(err, abs(dual_objective(probe, x0, xs, grads, f, 1.0, dual_mu(t, 1.0, beta))
                           - (t + 1) * _eq8_objective(probe, x0, xs, grads, f, mu8)) / scale)
        found = _numerical_maximiser(lambda x: _eq8_objective(x, x0, xs, grads, f, mu8), x0 + probe)  # noqa: B023
        expected = closed_form_update(x0, grads, 1.0, beta)
        err = max(err, _relative_error(found, expected), _relative_error(x0 + beta * grads.sum(0), expected))
    return Check("rho1-is-eq8-average", "Eq. 17 (rho=1) = Eq. 8", err, 1e-5, "match",
                 "Eq. 8's maximiser is x0 + beta*sum(g) = x_k + beta*g_k (RAC's step)")


def check_eq9_lines(beta: float = 0.1, seed: int = 3) -> tuple[Check, Check]:
    """Eq. 9's two lines as printed: neither is Eq. 8's maximiser with mu_k = 1/(2 beta (k+1))."""
    rng = np.random.default_rng(seed)
    err_line1 = err_line2 = 0.0
    for k in HORIZONS[1:]:
        _, grads, _ = _history(rng, k)
        x0 = np.zeros(grads.shape[1])
        maximiser = x0 + beta * grads.sum(0)                 # check_rho1_is_arithmetic_average
        line1 = x0 + beta * grads.mean(0)                    # x0 + beta/(k+1) sum_i g_i
        line2 = x0 + beta * (grads / np.arange(1, k + 2)[:, None]).sum(0)  # x_{i+1} = x_i + beta g_i/(i+1)
        err_line1 = max(err_line1, _relative_error(line1, maximiser))
        err_line2 = max(err_line2, _relative_error(line2, maximiser))
    note = "erratum E1: the maximiser is x0 + beta*sum(g) = x_k + beta*g_k; the 1/(k+1) is spurious"
    return (Check("eq9-line1-as-printed", "Eq. 9 line 1 vs Eq. 8", err_line1, 1e-3, "differ", note),
            Check("eq9-line2-as-printed", "Eq. 9 line 2 vs Eq. 8", err_line2, 1e-3, "differ", note))


# ----------------------------------------------------------------------------- Sec. III-B
def check_periodic_rule_accumulator(seed: int = 4) -> Check:
    """The O(d) recursive accumulator of the actor rule equals Eq. 18 written out (Eq. 17 per period)."""
    rng = np.random.default_rng(seed)
    beta, err = 0.05, 0.0
    for rho in RHOS:
        for K in (1, 2, 5, 7):
            theta = rng.standard_normal(6)
            rule = PeriodicPrimalDualRule(rho, K, theta)
            for _ in range(3):                               # three periods
                anchor, grads = theta.copy(), rng.standard_normal((K, 6))
                for g in grads:
                    rule.step(theta, g, beta)
                err = max(err, _relative_error(theta, closed_form_update(anchor, grads, rho, beta)))
    return Check("eq18-accumulator", "Alg. 1 l. 9-16 = Eq. 18", err, 1e-12, "match",
                 "recursive acc <- rho*acc + g equals the direct weighted sum")


def check_periodic_rule_reduces_to_rac(seed: int = 5) -> Check:
    """Eq. 18 with rho = 1 (any K), or K = 1 (any rho), lands where K steps of Eq. 19 / Eq. 5 do: the closed
    form, and the actor rule of the training loop (PeriodicPrimalDualRule against RAC's RegularGradientStep)."""
    rng = np.random.default_rng(seed)
    beta, err = 0.05, 0.0
    for rho, K in [(1.0, 1), (1.0, 2), (1.0, 5), (1.0, 13), (0.5, 1), (0.95, 1)]:
        theta0, grads = rng.standard_normal(6), rng.standard_normal((3 * K, 6))
        rac, pdrac = theta0.copy(), theta0.copy()
        rac_rule, pdrac_rule = RegularGradientStep(PlainStep(6)), PeriodicPrimalDualRule(rho, K, pdrac)
        for g in grads:                                   # three periods
            rac_rule.step(rac, g, beta)
            pdrac_rule.step(pdrac, g, beta)
        err = max(err, _relative_error(closed_form_update(theta0, grads[:K], rho, beta),
                                       theta0 + np.cumsum(beta * grads[:K], axis=0)[-1]),
                  _relative_error(pdrac, rac))
    return Check("eq18-rho1-is-eq5", "Eq. 18 (rho=1) = Eq. 5", err, 1e-12, "match",
                 "closed form and actor rule (PeriodicPrimalDualRule vs RAC's step) on random gradient sequences")


class ReweightedRACRule:
    """RAC's step theta += beta g_t, and at the end of every period of K steps the correction
    beta sum_j (c_j - 1) g_j with c = pdrac.period_weights: PD-RAC's periodic rule written as a reweighted RAC,
    from stored gradients and explicit weights (independently of PeriodicPrimalDualRule's accumulator)."""

    def __init__(self, rho: float, K: int) -> None:
        self.c = period_weights(K, rho)
        self.grads: list[np.ndarray] = []

    def step(self, theta: np.ndarray, g: np.ndarray, beta: float) -> None:
        theta += beta * g
        self.grads.append(g.copy())
        if len(self.grads) == len(self.c):
            theta += beta * ((self.c - 1.0) @ np.array(self.grads))
            self.grads = []

    def end_episode(self, theta: np.ndarray, beta: float) -> None:
        self.grads = []


def check_periodic_rule_is_reweighted_rac(steps: int = 5_000) -> Check:
    """PD-RAC(0.95, 5) = RAC with per-step factors c_j (sum K) applied at each period's end, on real trajectories:
    the difference PD-RAC - RAC is exactly the predicted sum_j (c_j - 1) beta g_j per period, not just non-zero."""
    c = period_weights(5, 0.95)
    err = abs(c.sum() - 5.0)
    seeds = derive_seeds(0)
    env = make_env(get_problem("inverted_pendulum"))
    reweighted = StepwiseActorCritic(env, RACConfig(learner="reference"), lambda theta, opt: ReweightedRACRule(0.95, 5),
                                     np.random.default_rng(seeds.agent), seeds.train_env, steps)
    reweighted.train(steps)
    env.close()
    pdrac = train_theta("pdrac", PDRACConfig(rho=0.95, K=5, learner="reference"), steps=steps)
    err = max(err, _relative_error(pdrac, reweighted.policy.theta))
    return Check("periodic-rule-is-reweighted-rac", "Eq. 18-19 = reweighted Eq. 5", err, 1e-10, "match",
                 f"c_j = K rho^(K-1-j) / sum rho^m = ({', '.join(f'{x:.3f}' for x in c)}) for rho 0.95, K 5, "
                 f"sum 5; InvertedPendulum, seed 0, {steps} samples")


def train_theta(algo: str, config, problem: str = "inverted_pendulum", seed: int = 0,
                steps: int = 5_000) -> np.ndarray:
    """Policy parameters after ``steps`` samples of RAC or PD-RAC (same seeds: same init and draws)."""
    factory = ALGORITHMS[algo][1]                  # on the path the config names, as the runs
    seeds = derive_seeds(seed)
    env = make_env(get_problem(problem))
    agent = factory(env, config, np.random.default_rng(seeds.agent), seeds.train_env, steps)
    agent.train(steps)
    env.close()
    return agent.parameters()["theta"]                   # a copy of the policy's theta


def check_pdrac_is_rac_on_trajectories(steps: int = 5_000) -> tuple[Check, Check]:
    """Sec. III-B's claim on a real problem: PD-RAC with rho = 1, or K = 1, is RAC; rho 0.95, K 5 is not."""
    rac = train_theta("rac", RACConfig(), steps=steps)
    err_equal = max(float(np.max(np.abs(train_theta("pdrac", PDRACConfig(rho=1.0, K=5), steps=steps) - rac))),
                    float(np.max(np.abs(train_theta("pdrac", PDRACConfig(rho=0.7, K=1), steps=steps) - rac))))
    err_table1 = float(np.max(np.abs(train_theta("pdrac", PDRACConfig(rho=0.95, K=5), steps=steps) - rac)))
    where = f"InvertedPendulum, seed 0, {steps} samples"
    return (Check("pdrac-rho1-is-rac", "Sec. III-B: rho=1 => RAC", err_equal, 1e-8, "match",
                  f"max |theta_PD-RAC - theta_RAC| for (rho 1, K 5) and (rho 0.7, K 1), {where}"),
            Check("pdrac-table1-is-not-rac", "rho=0.95, K=5 differs", err_table1, 1e-6, "differ",
                  f"guards the check above against passing vacuously, {where}"))


def theta_after(algo: str, preset: str, seed: int, steps: int, **overrides) -> np.ndarray:
    """Policy parameters after ``steps`` samples of a run of experiment's RunSpec (compiled learner)."""
    from runs.experiment import RunSpec, new_agent

    spec = RunSpec(problem="inverted_pendulum", algo=algo, preset=preset, steps=steps, seed=seed, overrides=overrides)
    env = make_env(get_problem(spec.problem))
    agent = new_agent(spec, env, derive_seeds(seed))
    agent.train(steps)
    env.close()
    return agent.parameters()["theta"]                   # a copy of the policy's theta


def relative_distance(a: np.ndarray, b: np.ndarray) -> float:
    """||a - b|| / ||b||: how far a policy ends from a reference policy, relative to its size."""
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def check_periodic_rule_moves_like_rac(steps: int = 30_000, seeds: tuple[int, ...] = (0, 1, 2)) -> Check:
    """In closed loop: PD-RAC(0.95, 5), a +-10% K-periodic reweighting of RAC's steps, ends no
    farther from RAC (same seed: same init, env seeds and noise) than RAC ends from RAC with another seed.

    Distances are ||theta - theta_RAC|| / ||theta_RAC|| after ``steps`` samples, means over ``seeds``; RAC
    with beta x 1.05 (a 5% step-size change) is printed beside them for scale.
    """
    beta = RACConfig().beta
    rac = {s: theta_after("rac", "paper", s, steps) for s in seeds}
    to_pdrac = np.mean([relative_distance(theta_after("pdrac", "paper", s, steps), rac[s]) for s in seeds])
    to_beta = np.mean([relative_distance(theta_after("rac", "paper", s, steps, beta=1.05 * beta), rac[s])
                       for s in seeds])
    to_seed = np.mean([relative_distance(rac[s], rac[t]) for s, t in zip(seeds, seeds[1:] + seeds[:1], strict=True)])
    return Check("periodic-rule-moves-like-rac", "Eqs. 18-19 ~ Eq. 5 in closed loop", float(to_pdrac),
                 float(to_seed), "match",
                 f"relative distance to RAC after {steps:,} samples, InvertedPendulum, paper preset, mean over "
                 f"seeds {', '.join(map(str, seeds))}: PD-RAC(0.95, 5) {to_pdrac:.2g}, RAC with beta x 1.05 "
                 f"{to_beta:.2g}; wanted: at most RAC's seed-to-seed distance {to_seed:.2g}")


def check_windowed_adam_moves_like_smaller_rac_steps(steps: int = 30_000, seeds: tuple[int, ...] = (0, 1)) -> Check:
    """The authors' rule in closed loop: one Adam step on K times a rho-weighted window mean every K samples
    moves like RAC-Adam (PD-RAC's alpha) with an actor step between beta / sqrt(K) and beta / K, not beta:
    Adam normalises the step, so K samples buy one step of size ~beta instead of K of them."""
    from algorithms.presets import preset_values

    pdrac = preset_values("authors", "inverted_pendulum", "pdrac")
    alpha, beta, K = pdrac["alpha"], pdrac["beta"], pdrac["K"]
    windowed = {s: theta_after("pdrac", "authors", s, steps) for s in seeds}
    distances = {label: np.mean([relative_distance(windowed[s], theta_after("rac", "authors", s, steps, alpha=alpha,
                                                                               beta=step)) for s in seeds])
                 for label, step in (("beta", beta), ("beta/sqrt(K)", beta / np.sqrt(K)), ("beta/K", beta / K))}
    smaller = min(distances["beta/sqrt(K)"], distances["beta/K"])
    return Check("windowed-adam-moves-like-smaller-rac-steps", "authors' window rule ~ RAC-Adam, beta/K..beta/sqrt(K)",
                 float(smaller), float(distances["beta"]), "match",
                 "relative distance of the authors' PD-RAC to RAC-Adam after "
                 f"{steps:,} samples, InvertedPendulum, authors preset, mean over seeds {', '.join(map(str, seeds))}: "
                 + ", ".join(f"{k} {v:.2g}" for k, v in distances.items())
                 + "; wanted: a smaller step nearer than beta")


# ----------------------------------------------------------------------------- Sec. II-B, V-B
def check_compatible_features_vs_autograd(seed: int = 6) -> Check:
    """Eq. 22: the analytic Phi(s, a) = d ln pi / d theta equals torch autograd (and ln pi torch's)."""
    import torch
    rng = np.random.default_rng(seed)
    err = 0.0
    for obs_dim, act_dim, sigma in [(5, 1, 1.0), (24, 4, 1.0513), (8, 2, 0.3)]:
        policy = LinearGaussianPolicy(obs_dim, act_dim, sigma, rng, init_std=0.5)
        policy.b[...] = rng.standard_normal(act_dim)
        z, a = rng.standard_normal(obs_dim), rng.standard_normal(act_dim)
        theta = torch.tensor(policy.theta, requires_grad=True)
        mean = theta[: act_dim * obs_dim].reshape(act_dim, obs_dim) @ torch.tensor(z) + theta[act_dim * obs_dim:]
        log_prob = torch.distributions.Normal(mean, sigma).log_prob(torch.tensor(a)).sum()
        log_prob.backward()
        err = max(err, float(np.max(np.abs(policy.compatible_features(z, a) - _gradient(theta)))),
                  abs(policy.log_prob(z, a) - log_prob.item()))
    return Check("eq22-phi-vs-autograd", "Eq. 22: Phi = dln pi/dth", err, 1e-12, "match", "torch is the oracle")


def check_critic_vs_autograd(seed: int = 7) -> Check:
    """Fig. 2: the hand-written critic forward and backward passes equal torch's."""
    import torch
    rng = np.random.default_rng(seed)
    err = 0.0
    for obs_dim in (2, 5, 24):
        critic = MLPCritic(obs_dim, rng)
        critic.params[...] += 0.1 * rng.standard_normal(critic.params.shape)  # non-zero biases too
        z_pair = rng.standard_normal((2, obs_dim))
        v = critic.values_and_grad(z_pair)
        tensors = [torch.tensor(p, requires_grad=True) for p in (critic.W1, critic.b1, critic.W2, critic.b2,
                                                                 critic.w3, critic.b3)]
        W1, b1, W2, b2, w3, b3 = tensors
        zt = torch.tensor(z_pair)
        vt = torch.tanh(torch.tanh(zt @ W1 + b1) @ W2 + b2) @ w3 + b3[0]
        vt[0].backward()
        grad_t = np.concatenate([_gradient(t).ravel() for t in tensors])
        err = max(err, float(np.max(np.abs(v - vt.detach().numpy()))),
                  float(np.max(np.abs(critic.grad - grad_t))))
    return Check("fig2-critic-vs-autograd", "Fig. 2 / Eq. 4: dV/dv", err, 1e-12, "match", "torch is the oracle")


def check_td_error() -> Check:
    """Eq. 3 by hand: bootstrap on truncation and on ordinary steps, not on termination."""
    cases = [  # (r, V(s), V(s'), gamma, terminated) -> delta
        ((1.0, 2.0, 3.0, 0.99, False), 1.0 + 0.99 * 3.0 - 2.0),
        ((1.0, 2.0, 3.0, 0.99, True), 1.0 - 2.0),
        ((-0.5, 0.25, -4.0, 0.9, False), -0.5 + 0.9 * -4.0 - 0.25),
    ]
    err = max(abs(td_error(*args) - want) for args, want in cases)
    return Check("eq3-td-error", "Eq. 3 (terminal mask)", err, 1e-15, "match", "hand-computed values")


def run_checks() -> list[Check]:
    """Every derivation check, in paper order."""
    return [check_td_error(), check_critic_vs_autograd(), check_compatible_features_vs_autograd(),
            *check_eq9_lines(), check_rho1_is_arithmetic_average(), check_eq17_is_eq11_maximiser(),
            check_eq15_as_printed(), check_periodic_rule_accumulator(), check_periodic_rule_reduces_to_rac(),
            check_periodic_rule_is_reweighted_rac(), *check_pdrac_is_rac_on_trajectories(),
            check_periodic_rule_moves_like_rac(), check_windowed_adam_moves_like_smaller_rac_steps()]


def markdown_table(checks: list[Check]) -> str:
    rows = ["| result | check | equation | max error | wanted | what |", "|---|---|---|---|---|---|"]
    for c in checks:
        wanted = f"{'<=' if c.expect == 'match' else '>'} {c.tolerance:.2g}"
        rows.append(f"| {'PASS' if c.passed else 'FAIL'} | `{c.name}` | {c.equation} | {c.bound} "
                    f"| {wanted} | {c.note} |")
    return ("# Derivation checks (Sec. III)\n\nGenerated by `python src/derivations.py` "
            "(`./run_all.sh derivations`). 'differ' rows measure an erratum in paper/errata.md.\n\n"
            + "\n".join(rows) + "\n")


RESULTS_JSON = REPO_ROOT / "paper" / "tables" / "derivations.json"
"""The checks' outcomes as data (report.py reads them; derivations.md is their rendering)."""


def results_json(checks: list[Check]) -> str:
    """derivations.json's text: per check its name, equation, result, the error as a decade (Check.bound: the same
    on every machine), the tolerance, whether it must match or differ, and what it measured."""
    records = {c.name: {"equation": c.equation, "passed": c.passed, "bound": c.bound, "tolerance": c.tolerance,
                        "expect": c.expect, "note": c.note} for c in checks}
    return json.dumps(records, indent=1, sort_keys=True, allow_nan=False) + "\n"


def read_results(path: Path = RESULTS_JSON) -> dict[str, dict]:
    """derivations.json: check name -> its record ({} when the file is missing: the checks have not run)."""
    return json.loads(path.read_text()) if path.exists() else {}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--no-write", action="store_true",
                        help="do not write paper/tables/derivations.md and derivations.json")
    args = parser.parse_args(argv)
    checks = run_checks()
    for check in checks:
        print(check.line())
    failed = [c.name for c in checks if not c.passed]
    print(f"{len(checks) - len(failed)} of {len(checks)} derivation checks passed"
          + (f"; FAILED: {', '.join(failed)}" if failed else ""))
    if not args.no_write:
        out = REPO_ROOT / "paper" / "tables" / "derivations.md"
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(markdown_table(checks))
        out.with_suffix(".json").write_text(results_json(checks))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
