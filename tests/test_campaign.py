"""The claims campaign at the paper's budget, its arms, its time box and its ledger."""
import json
from types import SimpleNamespace
from typing import cast

import numpy as np
import pytest

import campaign
from analysis import campaign_plan, render_campaign
from analysis.runs_table import REQUIRED_COLUMNS
from runs import checkpoints
from runs.batch import Outcome, print_plan, resumable_line, run_sweep
from runs.cli import main as sweep_main
from runs.experiment import DEFAULT_OUT
from runs.folders import policy_bytes, run_folder
from runs.profiles import TRAINING_SAMPLES_PER_SECOND, projected_core_hours
from synthetic_runs import write_meta

ARMS = len(campaign_plan.ARMS)
CELLS = len(campaign_plan.PROBLEMS) * ARMS
"""The campaign's cells: every arm on every problem."""
STAGED_CELLS = len(campaign_plan.FIRST_PROBLEMS) * ARMS
"""The cells stage two runs whatever their projection (the five faster problems')."""
LEDGER_RUNS = CELLS * 5 + STAGED_CELLS * 5
"""The ledger's runs with no open test anywhere: stage one in every cell, stage two in the staged cells."""


def test_arms_per_problem_and_the_matched_control_gets_pdracs_step_sizes():
    specs = campaign_plan.claim_specs(["inverted_pendulum", "lunar_lander"], [0, 1])
    assert len(specs) == 2 * 2 * len(campaign_plan.ARMS)
    assert [s.seed for s in specs[:2 * ARMS]] == [0] * 2 * ARMS          # seed-major: a stage fills cell by cell
    assert all(s.steps == 5_000_000 and s.eval_every == 10_000 and s.profile == "claims" for s in specs)
    matched = {s.problem: s.overrides for s in specs if s.algo == "rac" and s.overrides}
    assert matched == {"inverted_pendulum": {"alpha": 3e-4, "beta": 3e-5},
                       "lunar_lander": {"alpha": 4e-4, "beta": 4e-5}}
    assert {(s.algo, s.preset) for s in specs if not s.overrides} == {
        ("pdrac", "paper"), ("rac", "paper"), ("pdrac", "authors"), ("rac", "authors"), ("ppo_linear", "paper"),
        ("ars", "paper"), ("ppo_linear", "authors"), ("ars", "authors")}


def test_bipedal_walker_runs_last_and_problems_picks_problems(tmp_path, capsys):
    """The issue runs BipedalWalker "last, when the rest is done": its runs of every seed come after all the
    other problems' (those seed-major, BipedalWalker's arm-major: a cell's seeds together, so its verdicts
    come pair of cells by pair); --problems narrows the runs, not the ledger's cells."""
    specs = campaign_plan.claim_specs(["bipedal_walker", "mountain_car"], [0, 1])
    arms = len(campaign_plan.ARMS)
    assert [(s.problem, s.seed) for s in specs[:2 * arms:arms]] == [("mountain_car", 0), ("mountain_car", 1)]
    walker = specs[2 * arms:]
    assert [(s.problem, s.algo, s.preset, s.seed) for s in walker[:4]] == [
        ("bipedal_walker", "pdrac", "paper", 0), ("bipedal_walker", "pdrac", "paper", 1),
        ("bipedal_walker", "rac", "paper", 0), ("bipedal_walker", "rac", "paper", 1)]
    assert len(walker) == 2 * arms
    assert campaign.main(["--problems", "bipedal_walker", "--seeds", "0", "--out", str(tmp_path), "--dry-run"]) == 0
    assert f"claims campaign on bipedal_walker, seed 0: {ARMS} runs x 5,000,000 samples" in capsys.readouterr().out
    # stage two's value order keeps BipedalWalker's cells only where 10 seeds could decide a test: with no run
    # folders there is none, and the campaign says so instead of failing
    assert campaign.main(["--problems", "bipedal_walker", "--seeds", "5-9", "--out", str(tmp_path), "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "stage two's order (0 cells" in out
    assert "nothing to run: the value order keeps none of the cells of bipedal_walker" in out
    with pytest.raises(SystemExit):
        campaign.main(["--problems", "bipedal", "--dry-run", "--out", str(tmp_path)])
    assert ("unknown problem 'bipedal'; valid problems: inverted_pendulum, inverted_double_pendulum, "
            "inverted_pendulum_swingup, lunar_lander, mountain_car, bipedal_walker (or all)") in capsys.readouterr().err


def test_cells_run_a_cells_seeds_together_in_the_order_given(tmp_path, capsys):
    """--cells picks cells by name and runs them cell-major, in the order given (stage two's order)."""
    assert len(campaign_plan.CELL_IDS) == len(campaign_plan.PROBLEMS) * len(campaign_plan.ARMS)
    specs = campaign_plan.cell_specs(["lunar_lander/rac-authors-matched", "inverted_pendulum/pdrac-paper"], [5, 6])
    assert [(s.problem, s.algo, s.preset, s.seed, bool(s.overrides)) for s in specs] == [
        ("lunar_lander", "rac", "authors", 5, True), ("lunar_lander", "rac", "authors", 6, True),
        ("inverted_pendulum", "pdrac", "paper", 5, False), ("inverted_pendulum", "pdrac", "paper", 6, False)]
    assert campaign.main(["--cells", "mountain_car/ars-paper", "--seeds", "5-9", "--out", str(tmp_path),
                          "--dry-run"]) == 0
    assert "claims campaign on mountain_car/ars-paper, seeds 5-9: 5 runs x 5,000,000 samples" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        campaign.main(["--cells", "mountain_car/ars", "--dry-run", "--out", str(tmp_path)])
    assert "unknown cell 'mountain_car/ars'; valid cells: inverted_pendulum/pdrac-paper" in capsys.readouterr().err


def test_a_time_box_that_is_over_pauses_everything_and_writes_the_ledger(tmp_path, capsys):
    assert campaign.main(["--max-hours", "0.0001", "--seeds", "0", "--out", str(tmp_path), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert f"resumable: {CELLS} runs left" in out
    progress = (tmp_path / "claims" / "PROGRESS.md").read_text()     # both stages, whatever --seeds said
    assert f"0 of {LEDGER_RUNS} runs complete." in progress            # every cell x 5 + stage two's x 5
    assert "| inverted_pendulum/rac-authors-matched | 0-9 | 0 | 0 | 10 |" in progress      # by its --cells name
    assert "| bipedal_walker/rac-paper | 0-4 | 0 | 0 | 5 |" in progress
    assert f"Stage two leaves {ARMS} cells at seeds 0-4" in progress


def test_seed_ranges_compress_runs_of_consecutive_seeds():
    assert campaign_plan.seed_ranges([7, 0, 1, 2, 3, 4]) == "0-4, 7"
    assert campaign_plan.seed_ranges([3]) == "3" and campaign_plan.seed_ranges(range(10)) == "0-9"


def test_the_ledger_of_stage_two_covers_the_cells_it_runs_and_names_those_left_at_five_seeds(tmp_path):
    """Beyond stage one the ledger counts the seeds only in the cells stage two runs (stage_two_cells): with no
    open test anywhere, BipedalWalker's cells stay at seeds 0-4 and are named; a run of theirs that exists counts."""
    questions, _ = campaign_plan.questions_now(tmp_path)
    staged = campaign_plan.stage_two_cells(questions)
    assert len(staged) == STAGED_CELLS and not any(cell.startswith("bipedal_walker/") for cell in staged)
    extra = campaign_plan.arm_spec("bipedal_walker", ("pdrac", "paper"), 5)
    run_folder(tmp_path, extra).mkdir(parents=True)
    (run_folder(tmp_path, extra) / "run.json").write_text(json.dumps({"train_time_s": 3600.0, "eval_time_s": 0.0,
                                                                       "retest_time_s": 0.0, "git_commit": "abc"}))
    specs = campaign_plan.ledger_specs(range(5, 10), tmp_path, staged)
    assert len(specs) == LEDGER_RUNS + 1
    text = render_campaign.ledger(campaign_plan.progress(specs, tmp_path, campaign_plan.campaign_pace(specs, tmp_path)))
    assert "| mountain_car/ars-paper | 0-9 | 0 | 0 | 10 |" in text
    assert "| bipedal_walker/rac-paper | 0-4 | 0 | 0 | 5 |" in text
    assert "| bipedal_walker/pdrac-paper | 0-5 | 1 | 0 | 5 |" in text                  # the run that exists
    assert f"1 of {LEDGER_RUNS + 1} runs complete." in text
    assert (f"Stage two leaves {ARMS - 1} cells at seeds 0-4 (runs_in_stage_two: it runs every cell of "
            "inverted_pendulum, inverted_double_pendulum") in text
    assert ("and a cell of bipedal_walker, about an hour a run, only where an open test of its could be decided at "
            "10 seeds a side") in text and f"{campaign_plan.cell_id('bipedal_walker', campaign_plan.ARMS[-1])}." in text


def test_the_ledger_after_a_box_counts_the_runs_it_made_in_a_cell_outside_the_plan(tmp_path, monkeypatch):
    """--cells runs a BipedalWalker cell stage two leaves at five seeds: the ledger written after the box counts
    the run it made (its folder exists now) and no longer names the cell as left at seeds 0-4."""
    def sweep_that_completes_everything(specs, *args, **kwargs):
        for spec in specs:
            run_folder(tmp_path, spec).mkdir(parents=True)
            (run_folder(tmp_path, spec) / "run.json").write_text(json.dumps({"train_time_s": 3600.0}))
        return [Outcome(spec, "complete") for spec in specs]

    monkeypatch.setattr(campaign, "run_sweep", sweep_that_completes_everything)
    assert campaign.main(["--cells", "bipedal_walker/rac-paper", "--seeds", "5", "--out", str(tmp_path),
                          "--quiet"]) == 0
    progress = (tmp_path / "claims" / "PROGRESS.md").read_text()
    assert "| bipedal_walker/rac-paper | 0-5 | 1 | 0 | 5 |" in progress
    assert f"1 of {LEDGER_RUNS + 1} runs complete." in progress
    assert f"Stage two leaves {ARMS - 1} cells at seeds 0-4" in progress


def test_ledger_only_rewrites_the_ledger_and_runs_nothing(tmp_path, capsys):
    assert campaign.main(["--ledger-only", "--out", str(tmp_path)]) == 0         # --seeds 0-4: both stages still
    progress = (tmp_path / "claims" / "PROGRESS.md").read_text()
    assert f"0 of {LEDGER_RUNS} runs complete." in progress
    assert f"Stage two leaves {ARMS} cells at seeds 0-4" in progress
    assert sorted(p.name for p in (tmp_path / "claims").iterdir()) == ["PROGRESS.md"]
    assert "ledger: " in capsys.readouterr().out


def test_runs_another_campaign_completed_meanwhile_are_not_counted_left(tmp_path, capsys, monkeypatch):
    """Two campaigns on disjoint seeds share one data folder: the seed-4 one finishes runs the other left."""
    finished_elsewhere = campaign_plan.arm_spec("mountain_car", ("ars", "paper"), 0)

    def sweep_while_another_process_finishes_one(*args, **kwargs):
        outcomes = run_sweep(*args, **kwargs)
        run_folder(tmp_path, finished_elsewhere).mkdir(parents=True, exist_ok=True)
        (run_folder(tmp_path, finished_elsewhere) / "run.json").write_text("{}")
        return outcomes

    monkeypatch.setattr(campaign, "run_sweep", sweep_while_another_process_finishes_one)
    assert campaign.main(["--max-hours", "0.0001", "--seeds", "0", "--out", str(tmp_path), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert f"1 of {CELLS} runs complete (1 of them by another process)" in out
    assert f"resumable: {CELLS - 1} runs left" in out


def test_algo_runs_only_those_arms_and_the_plan_counts_complete_runs(tmp_path, capsys):
    spec = campaign_plan.arm_spec("mountain_car", ("ppo_linear", "paper"), 0)
    run_folder(tmp_path, spec).mkdir(parents=True)
    (run_folder(tmp_path, spec) / "run.json").write_text("{}")
    assert campaign.main(["--algo", "ppo_linear,ars", "--seeds", "0-1", "--out", str(tmp_path), "--dry-run"]) == 0
    out = capsys.readouterr().out
    arms = sum(arm[0] in ("ppo_linear", "ars") for arm in campaign_plan.ARMS)
    runs = arms * len(campaign_plan.PROBLEMS) * 2
    assert f"algorithms ppo_linear, ars: {runs} runs x 5,000,000 samples, 1 complete; the {runs - 1} left" in out
    assert "h on 1 worker)" in out
    with pytest.raises(SystemExit):
        campaign.main(["--algo", "ppo", "--dry-run", "--out", str(tmp_path)])
    assert "unknown algorithm 'ppo'; valid algorithms: ars, pdrac, ppo_linear, rac" in capsys.readouterr().err


def _paused_at(folder, samples: int, seconds: float) -> None:
    """A checkpoint in the format experiment.run writes, recording only what the ledger reads of it."""
    partial = cast(checkpoints.RunFields, {})          # no run's fields: the ledger reads none of them
    checkpoints.save(folder / "checkpoint.npz", partial, {"agent": SimpleNamespace(samples=samples),
                                                     "book": SimpleNamespace(train_time=seconds - 600.0,
                                                                             eval_time=600.0)})


def test_the_ledger_counts_complete_running_and_left_runs(tmp_path):
    specs = campaign_plan.claim_specs(["mountain_car"], [0, 1])
    done, paused = run_folder(tmp_path, specs[0]), run_folder(tmp_path, specs[len(campaign_plan.ARMS)])
    broken = run_folder(tmp_path, specs[len(campaign_plan.ARMS) + 1])
    done.mkdir(parents=True)
    (done / "run.json").write_text(json.dumps({"wall_time_s": 60.0, "train_time_s": 6000.0, "eval_time_s": 1100.0,
                                               "retest_time_s": 100.0, "git_commit": "abcdef123"}))  # resumed once
    paused.mkdir(parents=True)
    _paused_at(paused, 2_500_000, 3600.0)                 # half-way, at the pace of the complete run
    broken.mkdir(parents=True)
    (broken / "checkpoint.npz").write_bytes(b"")
    text = render_campaign.ledger(campaign_plan.progress(specs, tmp_path, campaign_plan.campaign_pace(specs, tmp_path)))
    assert "| mountain_car/pdrac-paper | 0-1 | 1 | 1 | 0 |" in text
    assert "| mountain_car/rac-paper | 0-1 | 0 | 1 | 1 |" in text
    assert "| mountain_car/pdrac-authors | 0-1 | 0 | 0 | 2 |" in text
    assert "Core-hours spent: 2.0 by the complete runs" in text and "and 1.0 by the paused ones" in text
    assert "abcdef1" in text and f"1 of {2 * ARMS} runs complete." in text
    assert ("Paused part-way: mountain_car/pdrac-paper seed 1 at 2,500,000 samples; mountain_car/rac-paper seed 1 at "
            "an unreadable checkpoint.") in text
    pace = campaign_plan.campaign_pace(specs, tmp_path)
    left = 1.0 + projected_core_hours(specs[1:len(campaign_plan.ARMS)] + specs[len(campaign_plan.ARMS) + 1:], pace)
    assert f"left: about {left:,.1f} at the campaign's own pace" in text


def test_the_campaigns_pace_comes_from_its_own_runs(tmp_path):
    """Measured where the campaign has runs of an algorithm, profiles.py's rate at the machine's measured pace
    on that problem where not, profiles.py's rate on a problem without runs."""
    specs = campaign_plan.claim_specs(["mountain_car"], [0])
    complete, paused = run_folder(tmp_path, specs[0]), run_folder(tmp_path, specs[1])    # PD-RAC and RAC, paper
    complete.mkdir(parents=True)
    (complete / "run.json").write_text(json.dumps({"train_time_s": 2000.0, "eval_time_s": 400.0,
                                                   "retest_time_s": 100.0}))
    paused.mkdir(parents=True)
    _paused_at(paused, 1_000_000, 500.0)
    pace = campaign_plan.campaign_pace(campaign_plan.claim_specs(campaign_plan.PROBLEMS, [0]), tmp_path)
    rates = TRAINING_SAMPLES_PER_SECOND["mountain_car"]
    assert pace["mountain_car"]["pdrac"] == 5_000_000 / 2500.0 and pace["mountain_car"]["rac"] == 2000.0
    machine = float(np.median([2000.0 / rates["pdrac"], 2000.0 / rates["rac"]]))
    assert pace["mountain_car"]["ars"] == pytest.approx(machine * rates["ars"])
    assert pace["lunar_lander"] == TRAINING_SAMPLES_PER_SECOND["lunar_lander"]


def test_the_plan_counts_what_paused_runs_have_done(tmp_path, capsys):
    spec = campaign_plan.arm_spec("mountain_car", ("pdrac", "paper"), 0)
    run_folder(tmp_path, spec).mkdir(parents=True)
    _paused_at(run_folder(tmp_path, spec), 4_000_000, 100.0)
    rates = {"mountain_car": {"pdrac": 1000.0}}                 # 1M samples left: 1,000 s
    print_plan("plan", [spec], tmp_path, 1, False, rates, "a table")
    assert "the 1 left projected at 0.3 core-hours (0.3 h on 1 worker), from a table" in capsys.readouterr().out
    assert "about 0.3 core-hours" in resumable_line([Outcome(spec, "paused")], tmp_path, rates)


def test_the_sweep_leaves_the_claims_profile_to_the_campaign(capsys):
    with pytest.raises(SystemExit):
        sweep_main(["--profile", "claims", "--dry-run"])
    assert "run by src/campaign.py" in capsys.readouterr().err


def test_the_sweep_leaves_the_control_profile_to_its_experiments(capsys):
    with pytest.raises(SystemExit):
        sweep_main(["--profile", "control", "--dry-run"])
    assert "src/matched_control.py" in capsys.readouterr().err


CURVE_HEAD = ",".join((*REQUIRED_COLUMNS, "best_samples"))


def _complete(root, problem, arm, finals, curve=None):
    """Minimal complete campaign runs (run.json with a final performance and the best policy's, a flat two-test
    curve at 0 and 5M samples, or ``curve``'s (samples, return) rows, one test episode each and the best-so-far
    test's samples per row, a policy.npz, the digests) for seeds 0, 1, ..."""
    for seed, value in enumerate(finals):
        folder = run_folder(root, campaign_plan.arm_spec(problem, arm, seed))
        folder.mkdir(parents=True)
        spec = campaign_plan.arm_spec(problem, arm, seed)
        rows = curve or [(0, value), (spec.steps, value)]
        best, lines, best_episodes = None, [], []
        for samples, ret in rows:
            if best is None or ret > best[1]:
                best = (samples, ret)
            lines.append(f"{samples},{ret},{best[1]},{ret},{best[0]}\n")
            best_episodes.append(best[1])
        (folder / "curve.csv").write_text(f"{CURVE_HEAD}\n" + "".join(lines))
        (folder / "policy.npz").write_bytes(policy_bytes({"theta": np.zeros(2)}))
        write_meta(folder, {"spec": {**vars(spec)}, "config": {}, "final_performance": float(np.mean(
            [r for _, r in rows][-100:])), "final_performance_best": float(np.mean(best_episodes[-100:])),
            "versions": {}})


def test_the_campaign_section_lists_every_run_by_seed(tmp_path):
    """The 5M runs seed by seed beside the paper's Table II value (the verdicts are claims.py's, not here)."""
    _complete(tmp_path, "inverted_pendulum", ("pdrac", "authors"), [1000.0, 999.5, 76.0])
    _complete(tmp_path, "inverted_pendulum", ("rac", "authors"), [15.0, 16.0])
    text = "\n".join(render_campaign.results_section(tmp_path))
    assert "| Inverted Pendulum | PD-RAC (authors) | 0, 1, 2 | 1000.0, 999.5, 76.0 | 691.8 ± 533.3 | 1000.0 ± 0.0 |" \
        in text
    assert "| Inverted Pendulum | RAC (authors) | 0, 1 | 15.0, 16.0 | 15.5 ± 0.7 | 215.4 ± 356.5 |" in text
    assert "verdict" not in text.split("| problem |")[1].lower()


def test_the_campaign_section_before_any_run(tmp_path):
    text = "\n".join(render_campaign.results_section(tmp_path))
    assert f"stage one (seeds 0-4): 0 of {CELLS * 5} runs complete; stage two (seeds 5-9): 0 complete" in text
    assert text.startswith("## At the paper's budget (5M samples): the claims campaign, run by run\n")
    assert "| problem |" not in text


def test_the_campaign_section_counts_both_stages_and_lists_stage_two_seeds(tmp_path):
    """The committed campaign's stage-one runs are counted against every cell's; a stage-two seed is listed beside
    them."""
    text = "\n".join(render_campaign.results_section(DEFAULT_OUT))
    assert f" of {CELLS * 5} runs complete" in text
    _complete(tmp_path, "mountain_car", ("ars", "paper"), [0.0] * 6)
    text = "\n".join(render_campaign.results_section(tmp_path))
    assert f"stage one (seeds 0-4): 5 of {CELLS * 5} runs complete; stage two (seeds 5-9): 1 complete" in text
    assert "| Mountain Car Continuous | ARS (paper) | 0, 1, 2, 3, 4, 5 |" in text
    plan = {"stage_two": {"cells": [{"cell": cell, "in_stage_two": not cell.startswith("bipedal_walker/")}
                                    for cell in campaign_plan.CELL_IDS]}}
    text = "\n".join(render_campaign.results_section(tmp_path, plan))
    assert (f"stage two (seeds 5-9): 1 of {STAGED_CELLS * 5} runs (the {STAGED_CELLS} cells it runs: stage two's "
            "plan, below) complete") in text
    _complete(tmp_path, "bipedal_walker", ("rac", "paper"), [0.0] * 7)           # seeds 5 and 6 outside the plan
    text = "\n".join(render_campaign.results_section(tmp_path, plan))
    assert (f"1 of {STAGED_CELLS * 5} runs (the {STAGED_CELLS} cells it runs: stage two's plan, below) and 2 outside "
            "it complete") in text


def test_the_curve_area_is_the_mean_test_return_over_training():
    """Trapezoid by hand: (0 + 10) / 2 * 10 + (10 + 30) / 2 * 10 = 250 over 20 samples."""
    from analysis.runs_table import curve_area

    assert curve_area(np.array([0.0, 10.0, 20.0]), np.array([0.0, 10.0, 30.0])) == 12.5


def _curves(level: dict, seeds: int = 5) -> dict:
    """Hand-made stage-one curves: every arm flat at 0 on every problem except the (problem, arm) -> level given,
    each seed shifted by a multiple of its index (so that the areas vary, and differ between arms)."""
    samples = np.arange(0.0, 50_000.0, 10_000.0)
    return {(p, a): {s: (samples, np.full(5, level.get((p, a), 0.0) + s * (1 + i / 10))) for s in range(seeds)}
            for p in campaign_plan.PROBLEMS for i, a in enumerate(campaign_plan.ARMS)}


def _row(text: str, label: str) -> list[str]:
    return next(line for line in text.splitlines() if line.startswith(f"| {label} |")).strip("|").split(" | ")


def test_the_curve_table_describes_each_difference_and_leaves_the_verdict_to_the_claims():
    pd_authors, rac_authors = ("pdrac", "authors"), ("rac", "authors")
    ahead = {(p, pd_authors): 50.0 for p in campaign_plan.PROBLEMS}
    text = "\n".join(render_campaign.curve_shape_section(_curves(ahead)))
    row = _row(text, "PD-RAC (authors) vs RAC (authors)")
    assert row[1] == "+49.8 (ahead at 100%, behind at 0% of tests; n = 5/5)"      # 50 - 2 x (1.3 - 1.2)
    assert len(row) == 1 + len(campaign_plan.PROBLEMS) and "**" not in text
    behind = {**ahead, ("mountain_car", rac_authors): 100.0}
    row = _row("\n".join(render_campaign.curve_shape_section(_curves(behind))), "PD-RAC (authors) vs RAC (authors)")
    assert row[5].startswith("-50.") and "behind at 100%" in row[5]
    row = _row("\n".join(render_campaign.curve_shape_section(_curves(ahead, seeds=4))),
               "PD-RAC (authors) vs RAC (authors)")
    assert row[1].startswith("+49.8") and row[1].endswith("; n = 4/4)")  # 50 - 1.5 x 0.1


def test_the_campaign_section_reads_the_runs_curves(tmp_path):
    arm = ("ars", "paper")
    _complete(tmp_path, "mountain_car", arm, [-0.125], curve=[(0, -0.5), (5_000_000, 0.25)])
    curves = render_campaign.campaign_curves(tmp_path)
    samples, returns = curves["mountain_car", arm][0]
    assert samples.tolist() == [0.0, 5_000_000.0] and returns.tolist() == [-0.5, 0.25]
    assert "ARS's test returns span [-0.5, 0.25] over 1 seed" in "\n".join(render_campaign.results_section(tmp_path))


def _runs_table(cells: dict):
    """A 5M runs table: (problem, arm) -> final performances (curve area = final performance)."""
    import pandas as pd

    from analysis.runs_table import RUNS_COLUMNS

    rows = []
    for (problem, arm), values in cells.items():
        for seed, value in enumerate(values):
            rows.append({"cell": campaign_plan.table_cell(problem, arm), "profile": "claims", "problem": problem,
                         "algo": arm[0], "preset": arm[1], "overrides": json.dumps(
                             campaign_plan.matched_overrides(problem, arm[1]) if len(arm) == 3 else {}, sort_keys=True),
                         "seed": seed, "steps": 5_000_000, "eval_every": 10_000, "eval_episodes": 5, "n_tests": 501,
                         "final_performance": float(value), "final_performance_best": float(value),
                         "best_policy_retest_mean": float("nan"), "curve_area": float(value),
                         "compute_seconds": 600.0, "learner": "compiled", "commit": "0" * 40, "config_hash": "x",
                         "cpu": "test machine", "blas_cores": "Haswell", "best_changes_in_final_tests": 0})
    return pd.DataFrame(rows, columns=list(RUNS_COLUMNS))


def test_stage_two_runs_first_the_cells_whose_open_tests_ten_seeds_could_decide():
    """From the 5M verdicts: an inconclusive claim's comparison without a significant difference whose MDD at 10
    seeds a side (projected from its spreads, at its Holm level) falls below the paper's Table II gap ranks its two
    cells first; an *undecided* Table II cell whose projected MDD stays above its difference is open but cannot be
    decided; comparisons of a claim already decided do not count; BipedalWalker cells with nothing to decide are
    left out."""

    from analysis.runs_table import read_paper_table2

    lunar = {"problem": "lunar_lander", "theirs": "rac", "theirs_preset": "paper",
             "status": "undecided", "std": [20.0, 20.0], "diff": 20.0, "mdd_alpha": 0.05 / 2,
             "margin": 1.0}
    verdicts = {"budgets": [
        {"profile": "claims", "paper_budget": True, "preset": "paper",
         "cells": [{"problem": "inverted_pendulum", "algo": "ars", "status": "undecided", "mdd": 1.0,
                    "ours": {"std": 300.0}, "paper": {"std": 231.0, "n": 30}, "diff": 100.0, "mdd_alpha": 0.05 / 24,
                    "margin": 10.0}],
         "claims": [{"claim": "better-than-rac", "measure": "final_performance", "status": "inconclusive",
                     "comparisons": [lunar]},
                    {"claim": "outperforms-ars", "measure": "curve_area", "status": "not supported",
                     "comparisons": [{**lunar, "theirs": "ars"}]}]},
        {"profile": "medium", "paper_budget": False, "preset": "paper", "claims": [
            {"claim": "better-than-rac", "measure": "final_performance", "status": "inconclusive",
             "comparisons": [{**lunar, "problem": "mountain_car"}]}]}]}
    questions = campaign_plan.open_questions(verdicts, _runs_table({}), read_paper_table2())
    (better,) = questions["lunar_lander/pdrac-paper"]
    assert better["could_change"] and better["difference"] == pytest.approx(155.77 + 16.73)   # the paper's gap
    from statsmodels.stats.power import TTestIndPower  # equal spreads and sizes: pooled = Welch

    effect = TTestIndPower().solve_power(effect_size=None, nobs1=10, alpha=0.05 / 2, power=0.8, ratio=1.0)
    assert better["mdd"] == pytest.approx(effect * 20, rel=1e-5)
    assert questions["lunar_lander/rac-paper"] == [better] and questions["lunar_lander/ars-paper"] == []
    (cell,) = questions["inverted_pendulum/ars-paper"]
    assert not cell["could_change"] and cell["difference"] == 100.0
    assert questions["mountain_car/pdrac-paper"] == []                      # a shorter budget's claims do not count
    pace = {p: {a: 5000.0 for a in ("pdrac", "rac", "ars", "ppo_linear")} for p in campaign_plan.PROBLEMS}
    order = [c["cell"] for c in campaign_plan.value_order(questions, pace)]
    assert order[:3] == ["lunar_lander/pdrac-paper", "lunar_lander/rac-paper", "inverted_pendulum/ars-paper"]
    assert not any(cell.startswith("bipedal_walker/") for cell in order)
    assert len(order) == len(campaign_plan.FIRST_PROBLEMS) * len(campaign_plan.ARMS)


def test_stage_two_plan_lists_each_open_test_once_with_its_projection_and_who_runs():
    """verdicts.json's stage_two (campaign_plan.stage_two_plan): each open test once, with its cells' seeds now,
    its MDD projected to 10 seeds a side and whether that could decide it; a BipedalWalker cell runs in stage two
    only where one of its tests could be decided (as value_order runs them), and REPORT.md's section says which
    stay at their seeds."""
    from analysis import render_runs
    from analysis.runs_table import read_paper_table2
    from analysis.stats import tost_reach

    lunar = {"problem": "lunar_lander", "theirs": "rac", "theirs_preset": "paper",
             "status": "undecided", "std": [20.0, 20.0], "diff": 20.0, "mdd_alpha": 0.05 / 2,
             "margin": 1.0}
    walker = {**lunar, "problem": "bipedal_walker", "std": [500.0, 500.0], "diff": 1.0}
    verdicts = {"budgets": [
        {"profile": "claims", "paper_budget": True, "preset": "paper",
         "cells": [{"problem": "bipedal_walker", "algo": "rac", "status": "undecided", "mdd": 1.0,
                    "ours": {"std": 10.0}, "paper": {"std": 10.0, "n": 30}, "diff": 100.0, "mdd_alpha": 0.05 / 24,
                    "margin": 10.0},
                   {"problem": "mountain_car", "algo": "ars", "status": "undecided", "mdd": 1.0,
                    "ours": {"std": 1.0}, "paper": {"std": 1.0, "n": 30}, "diff": 0.5, "mdd_alpha": 0.05 / 24,
                    "margin": 9.0}],
         "claims": [{"claim": "better-than-rac", "measure": "final_performance", "status": "inconclusive",
                     "comparisons": [lunar, walker]}]}]}
    runs = _runs_table({("lunar_lander", ("pdrac", "paper")): [1.0, 2.0, 3.0],
                        ("lunar_lander", ("rac", "paper")): [1.0, 2.0]})
    plan = campaign_plan.stage_two_plan(verdicts, runs, read_paper_table2())
    assert plan["seeds"] == 10
    tests = {(t["kind"], t["problem"]): t for t in plan["tests"]}
    assert len(tests) == len(plan["tests"]) == 4                           # a two-cell test is listed once
    assert tests["claim", "lunar_lander"]["cells"] == ["lunar_lander/pdrac-paper", "lunar_lander/rac-paper"]
    assert tests["claim", "lunar_lander"]["seeds_now"] == [3, 2]
    assert tests["claim", "lunar_lander"]["decides"] == "difference"
    # a small difference well inside its margin: 10 seeds could make TOST conclude (stats.tost_reach)
    mountain = tests["table2", "mountain_car"]
    assert mountain["decides"] == "equivalence" and mountain["mdd"] > mountain["difference"]
    assert mountain["tost_reach"] == pytest.approx(tost_reach(1.0, 10, 1.0, 30, 0.05 / 24))
    assert mountain["observed"] + mountain["tost_reach"] < mountain["margin"] == 9.0
    assert tests["table2", "bipedal_walker"]["could_change"] and not tests["claim", "bipedal_walker"]["could_change"]
    assert tests["claim", "bipedal_walker"]["difference"] == pytest.approx(145.13 - 39.76)   # the paper's gap
    cells = {c["cell"]: c for c in plan["cells"]}
    assert len(cells) == len(campaign_plan.CELL_IDS)
    assert cells["bipedal_walker/rac-paper"]["in_stage_two"] and cells["bipedal_walker/rac-paper"]["could_change"] == 1
    assert not cells["bipedal_walker/pdrac-paper"]["in_stage_two"] and cells["bipedal_walker/pdrac-paper"]["open"] == 1
    assert cells["mountain_car/ars-paper"]["in_stage_two"] and cells["mountain_car/ars-paper"]["open"] == 1
    assert cells["mountain_car/rac-paper"]["in_stage_two"] and cells["mountain_car/rac-paper"]["open"] == 0
    pace = {p: {a: 5000.0 for a in ("pdrac", "rac", "ars", "ppo_linear")} for p in campaign_plan.PROBLEMS}
    ordered = {c["cell"] for c in campaign_plan.value_order(campaign_plan.open_questions(verdicts, runs,
                                                                                         read_paper_table2()), pace)}
    assert ordered == {cell for cell, c in cells.items() if c["in_stage_two"]}       # the page and the runs agree
    now = {cell: 10 if cell == "lunar_lander/pdrac-paper" else 5 for cell in campaign_plan.CELL_IDS}
    by_seeds = campaign_plan.value_order(campaign_plan.open_questions(verdicts, runs, read_paper_table2()), pace, now)
    assert by_seeds[-1]["cell"] == "lunar_lander/pdrac-paper" and by_seeds[-1]["core_hours"] == 0   # complete: last
    assert by_seeds[0]["core_hours"] == pytest.approx(5 * 5_000_000 / 5000.0 / 3600.0)
    rules = {"power": 0.8, "paper_runs": 30}
    text = "\n".join(render_runs.stage_two_section({"stage_two": plan, "rules": rules}))
    assert "3 of the 4 tests whose cells lack 10 seeds could be decided at 10 seeds. " in text
    assert "80% power" in text and "paper's 30 runs" in text
    assert "| **yes** (equivalence) | runs |" in text and "| **yes** (a difference) | runs |" in text
    assert ("every cell of Inverted Pendulum, Inverted Double Pendulum, Inverted Pendulum Swingup, Lunar Lander "
            f"Continuous, Mountain Car Continuous, whatever its projection ({STAGED_CELLS} cells, "
            f"{STAGED_CELLS * 5} runs") in text
    assert ("a cell of Bipedal Walker (about an hour a run) only where a test of its could be decided at 10 seeds a "
            f"side: 1 of its {ARMS} cells, so {ARMS - 1} stay at the seeds they have.") in text
    assert ("| Bipedal Walker | PD-RAC clearly better than RAC on all six (final performance): PD-RAC (paper) vs RAC "
            "(paper) | 0 / 0 |") in text and text.count("| one side stays at 0 seeds |") == 1
    assert text.count("| runs |") == 3
    plan["tests"][0]["seeds_now"] = [10, 10]                            # a test whose cells have stage two's seeds
    ran = "\n".join(render_runs.stage_two_section({"stage_two": plan, "rules": rules}))
    assert "| done |" in ran and "| no: still open at 10 seeds" in ran    # it ran at them: no longer a projection
    assert "could be decided at 10 seeds; 1 has 10 seeds a side already (*done*) and stayed open" in ran
    only_walker = {**plan, "cells": [{**c, "in_stage_two": False} if c["problem"] == "bipedal_walker" else c
                                     for c in plan["cells"]]}
    walker_page = render_runs.stage_two_section({"stage_two": only_walker, "rules": rules})
    assert "| stays at 0 seeds |" in "\n".join(walker_page)
    assert "| Lunar Lander Continuous | PD-RAC clearly better than RAC on all six (final performance): PD-RAC (paper) "\
        "vs RAC (paper) | 3 / 2 |" in text


@pytest.mark.parametrize("flag", ["--cells", "--seeds", "--problems", "--algo", "--out"])
def test_an_empty_value_is_refused_not_read_as_not_given(flag, tmp_path, capsys, monkeypatch):
    """Issue 47 item 8: ``--cells ''`` once planned every cell."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exit_info:
        campaign.main([flag, "", "--dry-run", *(["--out", str(tmp_path)] if flag != "--out" else [])])
    assert exit_info.value.code == 2 and f"argument {flag}: empty" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("extra", [[], ["--ledger-only"], ["--dry-run"]])
@pytest.mark.parametrize("below", [False, True])
def test_an_out_that_is_a_file_is_refused_in_one_line_before_anything_runs(tmp_path, capsys, extra, below):
    """Issue 47 item 11: ``campaign --out FILE`` (or a folder below a file) once ended in a RunFolderError or
    NotADirectoryError traceback."""
    blocker = tmp_path / "a-file"
    blocker.write_text("mine")
    out = blocker / "results" if below else blocker
    with pytest.raises(SystemExit) as exit_info:
        campaign.main(["--out", str(out), "--seeds", "0", "--cells", "mountain_car/pdrac-paper", *extra])
    assert exit_info.value.code == 2 and f"{blocker} is a file, not a folder" in capsys.readouterr().err
    assert blocker.read_text() == "mine" and sorted(tmp_path.iterdir()) == [blocker]


def test_stage_three_adds_seeds_10_to_14_only_where_ten_left_a_test_open_that_fifteen_could_decide():
    """verdicts.json's stage_three (campaign_plan.stage_three_plan): the open tests whose cells have 10 seeds and
    whose MDD projected to 15 a side falls below the difference to detect; their cells, the core-hours of the
    seeds they lack (at each cell's median run) and the campaign command; a test with a cell short of 10 seeds is
    stage two's, not stage three's."""
    from analysis import render_runs
    from analysis.runs_table import read_paper_table2

    ten = [1.0 + i for i in range(10)]
    lunar = {"problem": "lunar_lander", "theirs": "rac", "theirs_preset": "paper", "status": "undecided",
             "std": [130.0, 130.0], "diff": 20.0, "mdd_alpha": 0.05 / 2, "margin": 1.0}
    verdicts = {"budgets": [{"profile": "claims", "paper_budget": True, "preset": "paper", "cells": [],
                             "claims": [{"claim": "better-than-rac", "measure": "final_performance",
                                         "status": "inconclusive", "comparisons": [lunar]}]}]}
    runs = _runs_table({("lunar_lander", ("pdrac", "paper")): ten, ("lunar_lander", ("rac", "paper")): ten})
    ten_seeds = campaign_plan.open_questions(verdicts, runs, read_paper_table2())["lunar_lander/pdrac-paper"][0]
    plan = campaign_plan.stage_three_plan(verdicts, runs, read_paper_table2())
    assert not ten_seeds["could_change"] and plan["seeds"] == 15             # 10 seeds could not, 15 can
    (test,) = plan["tests"]
    assert test["decides"] == "difference" and test["mdd"] < test["difference"] < ten_seeds["mdd"]
    assert [c["cell"] for c in plan["cells"]] == ["lunar_lander/pdrac-paper", "lunar_lander/rac-paper"]
    assert plan["cells"][0]["core_hours"] == pytest.approx(5 * 600.0 / 3600.0)      # 5 seeds at the median 600 s
    assert plan["command"] == ("python src/campaign.py --seeds 10-14 --cells lunar_lander/pdrac-paper,"
                               "lunar_lander/rac-paper")
    assert plan["command"] in "\n".join(render_runs.stage_three_section({"stage_three": plan}))
    short = _runs_table({("lunar_lander", ("pdrac", "paper")): ten, ("lunar_lander", ("rac", "paper")): ten[:5]})
    assert campaign_plan.stage_three_plan(verdicts, short, read_paper_table2())["tests"] == []
