"""REPORT.md's methods and rules (from verdicts.json's rules) and its glossary: each rule's text and each word's
definition written once, here."""
from __future__ import annotations

from analysis.judging import margin_rule
from analysis.records import Verdicts


def methods(verdicts: Verdicts) -> list[str]:
    """The methods and rules as a definition list (claims.py's module docstring, with the numbers verdicts.json was
    made with)."""
    r = verdicts["rules"]
    margin = f"{r['equivalence_margin']:.0%}"
    return [
        f"- **Families and levels**: significance level {r['alpha']}, Holm-adjusted within each family: a claim's "
        "comparisons on "
        "one measure; Table II's cells of one preset and measure. TOST's p is adjusted in its own family (the rows "
        "that have a margin), and both sizes are recorded in verdicts.json.",
        "- **Two tests together**: TOST (two one-sided Welch tests) first: within the margin is *reproduced* (a "
        "cell) or *equivalent* (a comparison), stated with the difference; else Welch's t-test: *higher* / *lower* "
        "or *ahead* / *behind*; else *undecided*, with the MDD.",
        "- **Margins** (the difference TOST counts as none; a margin of 0 tests no equivalence):",
        f"  - a Table II cell: {margin} of the paper's value;",
        f"  - a comparison at 5M: {margin_rule(margin, True)} (on curve area, which the paper does not tabulate, "
        "no such cap);",
        f"  - a comparison at a shorter budget: {margin_rule(margin, False)}.",
        f"- **MDD**: the difference the test detects with power {r['power']} at the family's strictest Holm level "
        "(the level / family size), from the noncentral t at Welch's degrees of freedom; as a % of the paper's value "
        "(a cell) or of the paper's PD-RAC value on the problem (a comparison).",
        f"- **Entries printed ± 0.00**: the zero-spread rank test: all our runs within the spread the entry allows "
        f"(Samuelson's bound over the paper's {r['paper_runs']} runs) is *reproduced*; otherwise its rank-test p "
        "enters the family (no effect size, so no MDD). On InvertedPendulum the runs at the cap are counted, and "
        f"against the paper's {r['paper_runs']} of {r['paper_runs']} Fisher's exact test is given beside them.",
        "- **Rank check**: beside Welch, Mann-Whitney's U (Holm in the same family); the comparisons where the two "
        "disagree are flagged in verdicts.json (`rank_test_disagrees`; all-or-nothing outcomes are bimodal).",
        "- **Claims**: a directional claim is *supported* when every comparison goes its way, *not supported* when "
        "one goes the other way or is equivalent, else *inconclusive* (*not testable* while one side has fewer than "
        "two runs); a claim of no difference is *supported* when equivalent, *not supported* when a difference is "
        "significant and not equivalent.",
    ]


GLOSSARY = {
    "reproduced": "a Table II cell whose mean TOST puts within the margin of the paper's (or, for an entry printed "
                  "± 0.00, every run within the spread it allows)",
    "higher / lower": "a cell significantly above / below the paper's value and not within the margin",
    "ahead / behind": "in one comparison of a claim, PD-RAC significantly above / below the other algorithm (Holm) "
                      "and the difference not within the margin",
    "equivalent": "a comparison whose difference TOST puts within the margin (or two sets of runs without spread and "
                  "with equal means)",
    "undecided": "neither a significant difference nor equivalence: stated with its MDD, or, where the "
                 "zero-spread rank test decided (no effect size, so no MDD), with its p",
    "supported / not supported / inconclusive": "a claim's verdict from its comparisons' (Methods)",
    "holds / contradicted / uninformative / undecided": "whether the step-size pattern \"RAC with PD-RAC's step "
                                                        "sizes ≥ PD-RAC > RAC\" holds in one setting: both of its "
                                                        "comparisons go its way / one is decided against it (PD-RAC "
                                                        "behind or equivalent to RAC, or ahead of the matched RAC) / "
                                                        "every arm solves the task without spread, so it cannot show "
                                                        "/ neither, its tests undecided",
    "not run / not testable": "a cell without runs / with fewer than two runs a side",
    "MDD": "minimum detectable difference: the true difference the test would find with 80% power",
    "TOST": "two one-sided tests: equivalence within a margin",
    "best so far, re-tested": "the paper's policy (Sec. V-C: tests of the best policy so far), re-tested: the "
                              "best-so-far policy played on 100 fresh episodes at the end of the run",
    "current policy": "the mean of the last 100 test episodes of the policy being trained (its last 20 tests of 5 "
                      "episodes, over the run's last 200k samples)",
    "within 10%": "beside *reproduced*: equivalent within the margin, though also significantly different",
    "final performance": "the mean of a run's last 100 test episodes (Sec. V-C); the paper tests the best policy so "
                         "far, so its measure is *best so far, re-tested* here; runs.csv's `final_performance` is the "
                         "*current policy*'s",
    "curve area": "the mean test return over the whole run: Fig. 3's curve as one number (Sec. VI-A)",
    "Table I / authors' code": "the two presets: Table I's settings as printed (`--preset paper`), and our "
                               "re-implementation of what the authors' released code runs (`--preset authors`; "
                               "its departures from Table I, A1-A24, in paper/errata.md); the authors' test schemes "
                               "are not part of it (tables/eval_protocol.md)",
    "Welch / Holm / margin": "Welch's t-test (unequal variances); Holm's step-down adjustment of a family's p values; "
                             "the difference TOST counts as none (Methods)",
    "matched control": "RAC given PD-RAC's alpha and beta, against the authors' PD-RAC (E19)",
    "arm": "one of the sets of runs a control experiment compares, e.g. PD-RAC, RAC, and RAC with PD-RAC's step sizes",
    "rho / K": "PD-RAC's weight of past gradients and its period: Eq. 18 re-anchors every K steps (Table I)",
    "alpha / beta": "the critic's and the actor's step sizes (Table I); the significance level is called the level",
    "cell / a side / (n)": "one problem, algorithm and preset's runs / each of the two sets of runs a test compares / "
                           "a mean's number of runs, e.g. 1000.0 ± 0.0 (3)",
    "Bullet / MuJoCo": "pybullet's pendulums, the paper's / gymnasium's MuJoCo pendulums, not in the paper (E22)",
    "plain steps / windowed Adam": "Table I's constant stochastic-approximation steps (E15) / the authors' Adam step "
                                   "on a window of K gradients (A5)",
    "terminal mask": "the critic's target drops V(s') at an episode's end (E9; the authors' code does not, E20)",
    "switch": "one of the authors' departures from Table I, set on its own (tables/authors_switches.md)",
    "re-scored": "a committed policy, frozen, played again under another test scheme "
                 "(tables/eval_protocol_rescored.md)",
    "IDP / Swingup": "InvertedDoublePendulum / InvertedPendulumSwingup (pybullet)",
    "claims profile": "5M samples per run, the runs every verdict here stands on; quick, medium and control are "
                      "short budgets (150-170k), never the paper's protocol",
    "campaign / stage one / two": "the claims profile's runs, trained in time boxes over many sessions "
                                  "(src/campaign.py) / its seeds 0-4 in every cell / seeds 5-9 added where they could "
                                  "decide",
    "time box / segment": "the hours one training session may take; a run paused at its end resumes from its "
                          "committed checkpoint, each stretch of it a segment (its cost counts every segment)",
    "ledger": "data/results/verifications.csv: every recorded rerun and whether it matched",
    "test schemes / generator": "how a test's episodes are seeded and played; the authors' PPO and RAC code each "
                                "draw them from their own generator (tables/eval_protocol.md)",
    "identical to the byte": "a rerun whose curve.csv, policy.npz and results equal the committed ones bit for bit",
}
"""Every word a verdict page uses, defined once (REPORT.md's glossary; the README links it)."""


def glossary() -> list[str]:
    return [f"- **{word}**: {meaning}." for word, meaning in GLOSSARY.items()]
