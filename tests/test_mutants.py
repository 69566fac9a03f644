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


def test_the_readme_counts_the_mutants_there_are():
    import mutants
    from conftest import REPO_ROOT

    text = " ".join((REPO_ROOT / "README.md").read_text().split())
    assert re.findall(r"applies (\d+) single-line bugs", text) == [str(len(mutants.MUTANTS))]


@pytest.mark.slow
def test_the_mutation_check_kills_a_mutant_end_to_end(capsys):
    import mutants

    assert mutants.main(["--only", "adam-eps-ignored"]) == 0
    assert "1 of 1 mutants killed" in capsys.readouterr().out
