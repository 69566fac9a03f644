"""Issue 12: the claims campaign at the paper's budget, its arms, its time box and its ledger."""
import json

import pytest

import campaign
from records import run_folder
from sweep import main as sweep_main


def test_arms_per_problem_and_the_matched_control_gets_pdracs_step_sizes():
    specs = campaign.claim_specs(["inverted_pendulum", "lunar_lander"], [0, 1])
    assert len(specs) == 2 * 2 * len(campaign.ARMS)
    assert [s.seed for s in specs[:14]] == [0] * 14                      # seed-major: a stage fills cell by cell
    assert all(s.steps == 5_000_000 and s.eval_every == 10_000 and s.profile == "claims" for s in specs)
    matched = {s.problem: s.overrides for s in specs if s.algo == "rac" and s.overrides}
    assert matched == {"inverted_pendulum": {"alpha": 3e-4, "beta": 3e-5},
                       "lunar_lander": {"alpha": 4e-4, "beta": 4e-5}}
    assert {(s.algo, s.preset) for s in specs if not s.overrides} == {
        ("pdrac", "paper"), ("rac", "paper"), ("pdrac", "authors"), ("rac", "authors"), ("ppo_linear", "paper"),
        ("ars", "paper")}


def test_a_time_box_that_is_over_pauses_everything_and_writes_the_ledger(tmp_path, capsys):
    assert campaign.main(["--max-hours", "0.0001", "--seeds", "0", "--out", str(tmp_path), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "resumable: 35 runs left" in out
    progress = (tmp_path / "claims" / "PROGRESS.md").read_text()
    assert "0 of 35 runs complete." in progress
    assert "| inverted_pendulum/rac-authors-alpha0.0003-beta3e-05 | 0-0 | 0 | 0 | 1 |" in progress


def test_the_ledger_counts_complete_running_and_left_runs(tmp_path):
    specs = campaign.claim_specs(["mountain_car"], [0, 1])
    done, paused = run_folder(tmp_path, specs[0]), run_folder(tmp_path, specs[len(campaign.ARMS)])
    done.mkdir(parents=True)
    (done / "run.json").write_text(json.dumps({"wall_time_s": 7200.0, "git_commit": "abcdef123"}))
    paused.mkdir(parents=True)
    (paused / "checkpoint.npz").write_bytes(b"")
    text = campaign.ledger(specs, tmp_path)
    assert "| mountain_car/pdrac-paper | 0-1 | 1 | 1 | 0 |" in text
    assert "| mountain_car/rac-paper | 0-1 | 0 | 0 | 2 |" in text
    assert "Core-hours spent: 2.0" in text and "abcdef1" in text and "1 of 14 runs complete." in text


def test_the_sweep_leaves_the_claims_profile_to_the_campaign(capsys):
    with pytest.raises(SystemExit):
        sweep_main(["--profile", "claims", "--dry-run"])
    assert "run by src/campaign.py" in capsys.readouterr().err


def test_the_sweep_leaves_the_control_profile_to_its_experiments(capsys):
    with pytest.raises(SystemExit):
        sweep_main(["--profile", "control", "--dry-run"])
    assert "src/matched_control.py" in capsys.readouterr().err


def _complete(root, problem, arm, finals):
    """Minimal complete campaign runs (run.json with a final performance) for seeds 0, 1, ..."""
    for seed, value in enumerate(finals):
        folder = run_folder(root, campaign.arm_spec(problem, arm, seed))
        folder.mkdir(parents=True)
        (folder / "run.json").write_text(json.dumps({"final_performance": value}))


@pytest.mark.parametrize("pdrac,rac,expected", [
    ([1000.0, 1000.0], [15.0, 400.0], "So far 2 of stage one's 5 seeds: not a verdict"),
    ([1000.0] * 5, [0.0, 100.0, 200.0, 300.0, 400.0],
     "PD-RAC's 1000 ± 0 reproduced; RAC's 215: consistent with the paper (our 95% CI [3.7, 396.3])"),
    ([1000.0, 999.5, 76.0, 1000.0, 1000.0], [15.0, 16.0, 17.0, 18.0, 19.0],
     "PD-RAC's 1000 ± 0 not reproduced; RAC's 215: not consistent with the paper"),
])
def test_the_inverted_pendulum_answer(tmp_path, pdrac, rac, expected):
    """Issue 12's direct question, answered from the runs: does the authors' PD-RAC reach 1000 +- 0 and their
    RAC 215 +- 356 at 5M? A verdict only with all five stage-one seeds (95% t-interval hand-checked)."""
    _complete(tmp_path, "inverted_pendulum", ("pdrac", "authors"), pdrac)
    _complete(tmp_path, "inverted_pendulum", ("rac", "authors"), rac)
    text = "\n".join(campaign.results_section(tmp_path))
    reached = sum(v >= 999.0 for v in pdrac)
    assert f"their PD-RAC reaches 1000 in {reached} of {len(pdrac)} seeds" in text
    assert expected in text
    assert "| Inverted Pendulum | RAC (authors) | " + ", ".join(map(str, range(len(rac)))) + " |" in text


def test_the_campaign_section_before_any_run(tmp_path):
    text = "\n".join(campaign.results_section(tmp_path))
    assert "0 of 175 runs complete" in text and "no run complete yet" in text and "| problem |" not in text
