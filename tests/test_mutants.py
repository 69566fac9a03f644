"""src/mutants.py (side stage): every curated single-line mutant still finds its line, and the mutation check
kills one end to end; README's count of them is the list's."""
import re

import pytest


def test_every_mutant_still_finds_its_line():
    """The curated mutants of src/mutants.py name lines that exist exactly once (they follow the code)."""
    import mutants
    from conftest import REPO_ROOT

    for mutant in mutants.MUTANTS:
        assert (REPO_ROOT / mutant.path).read_text().count(mutant.original) == 1, mutant.name
        assert all((REPO_ROOT / t.split("::")[0]).exists() for t in mutant.tests), mutant.name


def test_the_readme_points_at_the_mutation_log_which_counts_the_mutants_there_are():
    """The README states no count of its own: it links paper/tables/mutants.md, whose count is that of MUTANTS
    (the page itself is held to a full run's outcome below)."""
    import mutants
    from conftest import REPO_ROOT

    assert "[paper/tables/mutants.md](paper/tables/mutants.md)" in (REPO_ROOT / "README.md").read_text()
    log = (REPO_ROOT / "paper" / "tables" / "mutants.md").read_text()
    assert re.findall(r"\*\*(\d+) of (\d+) killed", log) == [(str(len(mutants.MUTANTS)),) * 2]


@pytest.mark.slow
def test_the_mutation_check_kills_a_mutant_end_to_end(capsys):
    import mutants

    assert mutants.main(["--only", "adam-eps-ignored"]) == 0
    assert "1 of 1 mutants killed" in capsys.readouterr().out


def test_the_log_page_lists_every_mutant_with_its_outcome_and_the_committed_one_says_all_were_killed():
    """paper/tables/mutants.md (written by a full run of src/mutants.py) is the evidence of README's "all are
    caught": every mutant there, killed; log_page escapes the pipes of code in a table cell."""
    import mutants
    from conftest import REPO_ROOT

    page = mutants.log_page([(m, i != 1) for i, m in enumerate(mutants.MUTANTS)])
    assert f"**{len(mutants.MUTANTS) - 1} of {len(mutants.MUTANTS)} killed.**" in page
    assert page.count("| killed |") == len(mutants.MUTANTS) - 1 and page.count("| **survived** |") == 1
    assert all(line.count(" | ") == 5 for line in page.splitlines() if line.startswith("| ") and "---" not in line)
    committed = (REPO_ROOT / "paper" / "tables" / "mutants.md").read_text()
    assert committed == mutants.log_page([(m, True) for m in mutants.MUTANTS])
