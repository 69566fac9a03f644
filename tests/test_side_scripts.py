"""The experiment scripts outside the main job still run end to end (tiny budgets; the real runs take minutes)."""
import pytest

import authors_switches
import peer_check_sb3


def test_authors_switches_writes_its_table(tmp_path):
    out = tmp_path / "switches.md"
    assert authors_switches.main(["--steps", "10000", "--seeds", "0", "--algos", "ars", "--workers", "1",
                                  "--out", str(out)]) == 0
    text = out.read_text()
    assert "| ars | authors preset |" in text and "| ars | paper preset |" in text
    assert text.count("| ars |") == 2 + len(authors_switches.SWITCHES["ars"])


def test_peer_check_runs_both_implementations(tmp_path):
    out = tmp_path / "peer.md"
    assert peer_check_sb3.main(["--steps", "2048", "--eval-every", "1024", "--seeds", "0", "--out", str(out)]) == 0
    assert "| 0 |" in out.read_text() and "speed ratio" in out.read_text()


def test_benchmark_reports_ratios(tmp_path):
    import benchmark
    out = tmp_path / "bench.md"
    assert benchmark.main(["--problems", "mountain_car", "--algos", "rac,ppo_linear", "--rollouts", "1",
                           "--repeats", "1", "--out", str(out)]) == 0
    text = out.read_text()
    rows = [line for line in text.splitlines() if line.startswith("| mountain_car")]
    assert [row.split(" | ")[1:3] for row in rows] == [["rac", "paper"], ["ppo_linear", "paper"], ["rac", "authors"]]
    cells = rows[0].split(" | ")
    assert cells[9].endswith("x") and float(cells[9][:-1]) > 0      # compiled / reference, for RAC
    assert rows[1].rstrip(" |").endswith("x")                       # PPO-Linear's ratio to SB3
    assert "JIT compile time" in text and "with an empty cache" in text
    assert "## Why the learner is compiled" in text and "| **sum** |" in text


def test_benchmark_projection_hand_computed(monkeypatch):
    import benchmark
    monkeypatch.setattr(benchmark, "test_steps_per_run", lambda problem: 2_500_000)
    raw = {"p": 10_000.0}
    rates = {("p", a): 5_000.0 for a in benchmark.ALGOS}
    eval_rates = {("p", a): 20_000.0 for a in benchmark.ALGOS}
    cost = benchmark.projected_paper_cost(rates, eval_rates, raw)
    # 4 algorithms x 30 seeds: 5M / 10k s, 5M / 5k s and 2.5M / 20k s per run
    assert cost["floor"] == pytest.approx(120 * 500 / 3600)
    assert cost["training"] == pytest.approx(120 * 1000 / 3600)
    assert cost["tests"] == pytest.approx(120 * 125 / 3600)


def test_every_mutant_still_finds_its_line():
    """The curated mutants of src/mutants.py name lines that exist exactly once (they follow the code)."""
    import mutants
    from conftest import REPO_ROOT

    for mutant in mutants.MUTANTS:
        assert (REPO_ROOT / mutant.path).read_text().count(mutant.original) == 1, mutant.name
        assert all((REPO_ROOT / t.split("::")[0]).exists() for t in mutant.tests), mutant.name


def test_the_mutation_check_kills_a_mutant_end_to_end(capsys):
    import mutants

    assert mutants.main(["--only", "adam-eps-ignored"]) == 0
    assert "1 of 1 mutants killed" in capsys.readouterr().out
